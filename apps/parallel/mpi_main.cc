// contactmg-mpi: `contactmg run` and `contactmg compare` on a distributed
// hierarchy (issue "MPI"), from the same parameter files:
//
//   mpiexec -n 4 contactmg-mpi run PARAMS.toml [--set section.key=value ...] [--json REPORT.json] [-q]
//   mpiexec -n 4 contactmg-mpi compare PARAMS.toml [--solvers tnnmg,pdas-mg,...] [--set ...] [--json F]
//   mpiexec -n 4 contactmg-mpi bench [--quick] [--output F] [--set ...]
//
// What runs in parallel so far: problem.type = elasticity | laplace with
// solver.type = mg | mg-cg (PCMG on ContactMG's prolongations,
// parallel/distributed_multigrid.hh); the scalar obstacle problem
// (obstacle.lower / obstacle.upper) and Signorini contact with a rigid
// obstacle (rotated frames) with solver.type = tnnmg, mmg, pdas-mg,
// pdas-cholmod (its direct solves by MUMPS in parallel), petsc-rsls,
// petsc-ssls; on the
// finest level or on all levels, nested or not (solver.levels,
// solver.nested; tnnmg and mmg also to discretization accuracy,
// solver.tolerance = "discretization"); mortar pairs ([[contact.pair]],
// contact and glued, dual basis; parallel/distributed_mortar.hh). Everything
// else (the standard multiplier basis, pairs beside an obstacle, pgs,
// large deformations, per-level solution files) is
// refused with a message naming the key, not ignored. The solution file of
// the finest level (output.write) is one HDF5 file written by all ranks and
// one XDMF file (apps/parallel/distributed_xdmf_writer.hh), published as
// contactmg run's output set (out/NAME.xdmf, out/NAME.h5).
//
// `compare` runs every solver on the finest level of one distributed problem
// in this one run, each from the same start, and measures each solution
// against a reference (TNNMG to 1e-13, or mg-cg to 1e-13 for a linear
// problem): the energy-norm difference ‖x − x_ref‖_A / ‖x_ref‖_A.
//
// Exit status as contactmg's: 0 success, 1 a solver did not converge,
// 2 bad input, 3 other errors. An error on one rank ends the whole run
// (MPI_Abort) after that rank printed it with its number.
#include <fmt/format.h>
#include <mpi.h>
#include <petscsys.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "apps/compare_command.hh"
#include "apps/json.hh"
#include "apps/mesh_input.hh"
#include "apps/output_set.hh"
#include "apps/parallel/distributed_xdmf_writer.hh"
#include "apps/parallel/mpi_level.hh"
#include "apps/parallel/mpi_pairs.hh"
#include "apps/parameters.hh"
#include "apps/problem_data.hh"
#include "apps/run_config.hh"
#include "grid/gmsh_reader.hh"
#include "parallel/petsc_handle.hh"
#include "parallel/rank_colouring.hh"

namespace {

using namespace cmg;
using apps::InputError;
namespace mpi = apps::mpi;

struct Options {
  std::string parameter_file, json_report, output_directory = "out";
  std::string data_directory = CONTACTMG_DATA_DIR_DEFAULT, bench_output = "out/bench_mpi.json";  // bench
  bool quick = false;
  std::vector<std::string> overrides, solvers;  // solvers: compare's --solvers
  bool quiet = false;
};

/// What the parallel path cannot do yet, as an InputError naming the key;
/// `types`: the solvers the run will use.
void check_supported(const apps::RunConfig& c, const std::vector<std::string>& types) {
  auto refuse = [&](const std::string& what) {
    throw InputError(fmt::format("{}: {} is not available in contactmg-mpi yet (run it with contactmg)", c.file, what));
  };
  if (c.problem != "elasticity" && c.problem != "laplace" && c.problem != "obstacle" && c.problem != "signorini")
    refuse(fmt::format("problem.type = \"{}\"", c.problem));
  if (!c.contact.pairs.empty() && c.has_obstacle()) refuse("[[contact.pair]] beside a rigid obstacle");
  for (const apps::PairInput& pair : c.contact.pairs)
    if (pair.basis == "standard") refuse(fmt::format("[{}]: basis = \"standard\"", pair.where));
  if (c.problem == "signorini" && !c.has_obstacle() && c.contact.pairs.empty())
    refuse("signorini without a rigid obstacle or a contact pair");
  if (c.large_deformation()) refuse("a material model other than linear");
  const std::vector<std::string> available = mpi::parallel_solvers(c);
  for (const std::string& t : types)
    if (std::find(available.begin(), available.end(), t) == available.end()) {
      std::string list;
      for (const std::string& a : available) list += (list.empty() ? "" : ", ") + a;
      refuse(fmt::format("solver '{}' for problem.type = \"{}\" (in parallel: {})", t, c.problem, list));
    }
  if (c.solver.pre_smoothing != c.solver.post_smoothing)
    refuse("solver.pre_smoothing different from solver.post_smoothing");
  if (c.solver.smoother != "symmetric") refuse(fmt::format("solver.smoother = \"{}\"", c.solver.smoother));
  if (c.write_output && c.output_per_level) refuse("output.per_level = true (contactmg-mpi writes the finest level)");
}

/// The input, read on every rank, its errors agreed on collectively, and the
/// distributed hierarchy.
struct Input {
  apps::RunConfig cfg;
  grid::LoadedMesh loaded;
  apps::ProblemData data;
  std::optional<parallel::DistributedGridHierarchy> hierarchy;
  double t_mesh = 0, t_hierarchy = 0;
};

/// `solvers` empty: solver.type of the file.
std::unique_ptr<Input> read_input(const Options& o, std::vector<std::string>* solvers) {
  const double t0 = MPI_Wtime();
  auto in = std::make_unique<Input>();
  std::string bad;
  try {
    in->cfg = apps::read_run_config(o.parameter_file, o.overrides);
    if (solvers && solvers->empty()) *solvers = mpi::parallel_solvers(in->cfg);
    check_supported(in->cfg, solvers ? *solvers : std::vector<std::string>{in->cfg.solver.type});
    in->loaded = apps::load_run_mesh(in->cfg);
    apps::check_ambiguous_names(in->cfg, in->loaded.mesh);
    in->data = apps::resolve_problem(in->cfg, in->loaded.mesh, apps::body_materials(in->cfg, in->loaded.mesh));
  } catch (const InputError& e) {
    bad = e.what();
  }
  mpi::agree_on_input_error(bad);
  in->t_mesh = mpi::max_over_ranks(MPI_Wtime() - t0);

  const double t = MPI_Wtime();
  const apps::RunConfig& cfg = in->cfg;
  try {  // more ranks than cells, even after the allowed refinements: the same on every rank
    in->hierarchy.emplace(
        MPI_COMM_WORLD, in->loaded.mesh, cfg.levels, in->loaded.projector.get(),
        cfg.tet_refinement == "bey" ? grid::TetRefinement::bey : grid::TetRefinement::shortest_diagonal);
  } catch (const std::invalid_argument& e) {
    throw InputError(
        fmt::format("{}: {} (mesh.levels = {} allows that many refinements before partitioning; use "
                    "fewer ranks or a finer mesh)",
                    cfg.file, e.what(), cfg.levels));
  }
  in->t_hierarchy = mpi::max_over_ranks(MPI_Wtime() - t);
  return in;
}

/// Rank 0: the report under a temporary name, renamed when complete, so that
/// a run that dies (a killed rank ends them all) leaves no report that looks
/// finished.
void write_report(const apps::Json& report, const std::string& path) {
  if (path.empty()) return;
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    out << report.dump() << "\n";
    out.close();
    if (!out) throw std::runtime_error("cannot write " + partial);
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename " + partial + " to " + path);
}

/// One solved level: its report entry and its solution in global
/// coordinates (owned dofs), the start of the next level when nested.
struct LevelOutcome {
  apps::Json report = apps::Json::object();
  parallel::Handle<Vec> u;
  bool converged = false;
  std::vector<apps::Field> fields;  ///< the solution file's, on the local mesh (when asked for)
};

LevelOutcome solve_level(const apps::RunConfig& cfg, const apps::ProblemData& data,
                         const parallel::DistributedGridHierarchy& h, int level, const LevelOutcome* previous,
                         bool quiet, int rank, bool with_fields) {
  mpi::LevelProblem p = mpi::assemble_level(cfg, data, h, level);
  p.nested_start = previous != nullptr;
  parallel::Handle<Vec> x = mpi::start_vector(h, p, previous ? previous->u.get() : nullptr);
  LevelOutcome out;
  apps::Json& report = out.report;
  const parallel::DistributedLevel& fine = h.level(level);
  const int d = p.sys.block_size;
  report["level"] = level + h.replicated_refinements();
  report["dofs"] = fine.n_global_nodes * d;
  const mpi::SolverOutcome s = mpi::run_solver(cfg.solver.type, cfg, h, p, x, quiet, report);
  out.converged = s.converged;
  mpi::report_contact(h, p, x, report);
  mpi::check_unconstrained_contact_nodes(cfg, h, p, x);
  const double energy = mpi::physical_energy(p, x);
  report["energy"] = energy;
  report["iterations"] = s.iterations;
  report["converged"] = out.converged;
  // Per rank (rank 0 reports): owned dofs, its own times and what it sent.
  // The rank colouring of the parallel sweeps (parallel/rank_colouring.hh):
  // each rank's colour and its interface nodes (those with off-rank
  // couplings, swept colour by colour after a ghost update each).
  const parallel::RankColouredOrder order(p.sys.A, d);
  constexpr int n_figures = 9;
  const double mine[n_figures] = {static_cast<double>(p.sys.fixed.size()),
                                  p.rank_assembly_seconds,
                                  s.rank_setup_seconds,
                                  s.rank_solve_seconds,
                                  s.rank_communication.bytes_sent,
                                  s.rank_communication.messages_sent,
                                  s.rank_communication.reductions,
                                  static_cast<double>(order.colour()),
                                  static_cast<double>(order.interface().size())};
  std::vector<double> all(static_cast<std::size_t>(n_figures) * h.n_ranks());
  MPI_Gather(mine, n_figures, MPI_DOUBLE, all.data(), n_figures, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  apps::Json owned_dofs = apps::Json::array(), per_rank = apps::Json::array();
  for (int r = 0; r < h.n_ranks(); ++r) {
    const double* f = all.data() + static_cast<std::size_t>(n_figures) * r;
    owned_dofs.push_back(static_cast<long>(f[0]));
    apps::Json row = apps::Json::object();
    row["rank"] = r;
    row["dofs"] = static_cast<long>(f[0]);
    row["time_assembly"] = f[1];
    row["time_setup"] = f[2];
    row["time_solve"] = f[3];
    row["bytes_sent"] = f[4];
    row["messages_sent"] = f[5];
    row["reductions"] = f[6];
    row["colour"] = static_cast<long>(f[7]);
    row["interface_nodes"] = static_cast<long>(f[8]);
    per_rank.push_back(std::move(row));
  }
  report["rank_colours"] = order.n_colours();
  report["owned_dofs_per_rank"] = std::move(owned_dofs);
  report["per_rank"] = std::move(per_rank);
  report["time_assembly"] = p.assembly_seconds;
  if (!cfg.contact.pairs.empty()) {  // part of the assembly
    report["mortar"] = apps::Json::object();
    report["mortar"]["seconds"] = p.mortar_seconds;
    report["mortar"]["master_faces_received"] = p.master_faces_received;
  }
  report["time_setup"] = s.setup_seconds;
  report["time_solve"] = s.solve_seconds;
  if (rank == 0)
    fmt::print(
        "contactmg-mpi: level {} ({} dofs, {} ranks): {} {} after {} iterations, energy {:.12e}; "
        "assembly {:.2f} s, setup {:.2f} s, solve {:.2f} s\n",
        level + h.replicated_refinements(), fine.n_global_nodes * d, h.n_ranks(), cfg.solver.type,
        out.converged ? "converged" : "did NOT converge", s.iterations, energy, p.assembly_seconds, s.setup_seconds,
        s.solve_seconds);
  if (with_fields) out.fields = mpi::output_fields(data, h, p, x);
  mpi::to_global(p, x);  // the solution in global coordinates
  out.u = std::move(x);
  return out;
}

/// The solution file of the finest level: rank 0 makes the run folder and
/// the run id, every rank writes its part (apps/parallel/
/// distributed_xdmf_writer.hh). `set` gets rank 0's unpublished set.
void write_solution_file(const Options& o, const apps::RunConfig& cfg, const parallel::DistributedLevel& level,
                         const std::vector<apps::Field>& fields, bool converged, int rank,
                         std::optional<apps::OutputSet>& set) {
  std::string folder, run_id, error;
  if (rank == 0) {
    try {
      run_id = apps::make_run_id();
      set.emplace(o.output_directory, cfg.output_name, run_id);
      folder = set->folder();
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  auto broadcast = [](std::string& v) {
    int n = static_cast<int>(v.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
    v.resize(n);
    MPI_Bcast(v.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
  };
  broadcast(error);
  if (!error.empty()) throw std::runtime_error(error);
  broadcast(folder);
  broadcast(run_id);
  mpi::write_distributed_xdmf(MPI_COMM_WORLD, folder, cfg.output_name, level, fields,
                              apps::OutputMark{run_id, converged});
  if (set) {
    set->add(cfg.output_name + ".h5");
    set->add(cfg.output_name + ".xdmf");
  }
}

/// `bench_report`: the report also goes there (bench's cases).
int run(const Options& o, int rank, int ranks, apps::Json* bench_report = nullptr) {
  const double t0 = MPI_Wtime();
  const std::unique_ptr<Input> in = read_input(o, nullptr);
  const apps::RunConfig& cfg = in->cfg;
  const parallel::DistributedGridHierarchy& h = *in->hierarchy;

  // The levels to solve, as contactmg run's solver.levels / first_level
  // (counted from the mesh file; levels below the partitioned one are not
  // distributed and are skipped).
  std::vector<int> levels;
  const int finest = h.n_levels() - 1;
  if (cfg.solver.levels == "all")
    for (int l = std::max(0, cfg.solver.first_level - h.replicated_refinements()); l <= finest; ++l)
      levels.push_back(l);
  if (levels.empty()) levels.push_back(finest);

  apps::Json report = apps::Json::object();
  report["parameters"] = cfg.file;
  report["problem"] = cfg.problem;
  report["ranks"] = ranks;
  report["replicated_refinements"] = h.replicated_refinements();
  report["nested"] = cfg.solver.nested;
  report["levels"] = apps::Json::array();
  std::optional<LevelOutcome> last;
  bool all_converged = true;
  for (int l : levels) {
    LevelOutcome lo = solve_level(cfg, in->data, h, l, cfg.solver.nested && last ? &*last : nullptr, o.quiet, rank,
                                  cfg.write_output && l == levels.back());
    all_converged = all_converged && lo.converged;
    report["levels"].push_back(lo.report);
    last = std::move(lo);
  }
  // The finest level's results at the top, as contactmg's result.
  for (const char* key : {"level", "dofs", "energy", "iterations", "converged", "contact_force", "active_nodes",
                          "active_dofs", "energy_increases", "owned_dofs_per_rank"})
    if (last->report.has(key)) report[key] = last->report.at(key);
  std::optional<apps::OutputSet> files;  // rank 0's; published after the collective write
  if (cfg.write_output) {
    const double t = MPI_Wtime();
    write_solution_file(o, cfg, h.level(levels.back()), last->fields, all_converged, rank, files);
    report["run_id"] = files ? files->run_id() : std::string();
    report["time_output"] = mpi::max_over_ranks(MPI_Wtime() - t);
  }
  const double t_total = mpi::max_over_ranks(MPI_Wtime() - t0);
  report["time_mesh"] = in->t_mesh;
  report["time_hierarchy"] = in->t_hierarchy;
  report["time_total"] = t_total;
  if (rank != 0) return all_converged ? 0 : 1;
  if (files) {
    files->publish();
    if (!o.quiet)
      fmt::print("output: {}/{}.xdmf (run {}{})\n", o.output_directory, cfg.output_name, files->run_id(),
                 all_converged ? "" : ", NOT CONVERGED");
  }
  if (!bench_report)  // bench prints its own line per case
    fmt::print("contactmg-mpi: {} on {} rank(s): mesh {:.2f} s, hierarchy {:.2f} s, total {:.2f} s{}\n", cfg.problem,
               ranks, in->t_mesh, in->t_hierarchy, t_total, all_converged ? "" : "; a level did NOT converge");
  write_report(report, o.json_report);
  if (bench_report) *bench_report = std::move(report);
  return all_converged ? 0 : 1;
}

/// `contactmg-mpi bench`: `contactmg bench`'s fixed set, each case a `run`
/// in this one mpiexec job; one JSON file (rank 0) with every case's report.
int bench(const Options& o, int rank, int ranks) {
  struct Case {
    std::string name, file;
    std::vector<std::string> sets;
  };
  const bool q = o.quick;
  auto levels = [q](int full, int quick) { return fmt::format("mesh.levels={}", q ? quick : full); };
  const std::vector<Case> cases = {
      {"membrane_exact_nested_discretization",
       "membrane_exact.toml",
       {levels(8, 4), "solver.nested=true", "solver.levels=all", "solver.tolerance=discretization"}},
      {"hertz_sphere_uniform_tnnmg_nested",
       "hertz_sphere_uniform.toml",
       {"mesh.size=0.5", levels(4, 1), "solver.nested=true", "solver.levels=all"}},
      {"hertz_sphere_uniform_pdas_mg_nested",
       "hertz_sphere_uniform.toml",
       {"mesh.size=0.5", levels(4, 1), "solver.nested=true", "solver.levels=all", "solver.type=pdas-mg"}},
      {"membrane_obstacle_tnnmg", "membrane_obstacle.toml", {levels(8, 4)}},
      {"membrane_obstacle_tnnmg_nested",
       "membrane_obstacle.toml",
       {levels(8, 4), "solver.nested=true", "solver.levels=all"}},
      {"hertz_cylinder_tnnmg", "hertz_cylinder.toml", {levels(5, 2)}},
      {"hertz_sphere_tnnmg", "hertz_sphere.toml", {levels(3, 1)}},
      {"indentation_tnnmg", "indentation.toml", {levels(3, 1)}},
      {"hertz_two_cylinders_mortar_tnnmg", "hertz_two_cylinders.toml", {levels(5, 2)}},
      {"hertz_sphere_on_block_mortar_tnnmg", "hertz_sphere_on_block.toml", {levels(3, 1)}},
      {"cube_tet4_mg_cg", "cube.toml", {levels(4, 2)}},
      {"cube_hex8_mg_cg", "cube_hex.toml", {levels(4, 2)}},
  };
  apps::Json report = apps::Json::object();
  report["ranks"] = ranks;
  report["quick"] = q;
  report["cpu"] = apps::cpu_model();
  report["cases"] = apps::Json::array();
  int status = 0;
  for (const Case& c : cases) {
    Options co = o;
    co.parameter_file = (std::filesystem::path(o.data_directory) / c.file).string();
    co.overrides = c.sets;
    co.overrides.push_back("output.write=false");
    co.overrides.insert(co.overrides.end(), o.overrides.begin(), o.overrides.end());
    co.json_report.clear();
    co.quiet = true;
    apps::Json r = apps::Json::object();
    int code = 0;
    std::string message;
    try {
      code = run(co, rank, ranks, &r);
    } catch (const mpi::ReportedInputError&) {  // printed by the rank that found it
      code = 2;
    } catch (const InputError& e) {
      code = 2;
      message = e.what();
    }
    if (rank != 0) continue;
    if (!message.empty()) fmt::print(stderr, "contactmg-mpi: {}: error: {}\n", c.name, message);
    apps::Json entry = apps::Json::object();
    entry["name"] = c.name;
    entry["parameters"] = c.file;
    entry["status"] = code;
    if (code <= 1) {
      const apps::Json& l = r.at("levels").at(r.at("levels").size() - 1);
      fmt::print("bench: {}: {} dofs, {} iterations, set-up {:.2f} s, solve {:.2f} s, whole run {:.2f} s{}\n", c.name,
                 l.at("dofs").number(), l.at("iterations").number(), l.at("time_setup").number(),
                 l.at("time_solve").number(), r.at("time_total").number(), code == 1 ? " (NOT CONVERGED)" : "");
    }
    entry["report"] = std::move(r);
    report["cases"].push_back(std::move(entry));
    status = std::max(status, code);
  }
  if (rank == 0) write_report(report, o.bench_output);
  return status;
}

/// ‖x − y‖_A / ‖y‖_A (collective).
double energy_norm_difference(Mat A, Vec x, Vec y) {
  parallel::Handle<Vec> d, Ad;
  CMG_PETSC_CALL(VecDuplicate(x, d.out()));
  CMG_PETSC_CALL(VecDuplicate(x, Ad.out()));
  CMG_PETSC_CALL(VecWAXPY(d, -1.0, y, x));
  CMG_PETSC_CALL(MatMult(A, d, Ad));
  PetscScalar dAd = 0, yAy = 0;
  CMG_PETSC_CALL(VecDot(d, Ad, &dAd));
  CMG_PETSC_CALL(MatMult(A, y, Ad));
  CMG_PETSC_CALL(VecDot(y, Ad, &yAy));
  return yAy > 0 ? std::sqrt(std::max(0.0, static_cast<double>(dAd)) / yAy) : std::sqrt(std::max(0.0, dAd));
}

int compare(Options o, int rank, int ranks) {
  const double t0 = MPI_Wtime();
  std::vector<std::string> solvers = o.solvers;
  const std::unique_ptr<Input> in = read_input(o, &solvers);
  const apps::RunConfig& cfg = in->cfg;
  const parallel::DistributedGridHierarchy& h = *in->hierarchy;
  const mpi::LevelProblem p = mpi::assemble_level(cfg, in->data, h, h.n_levels() - 1);
  const parallel::Handle<Vec> start = mpi::start_vector(h, p, nullptr);

  // The reference: TNNMG (mg-cg for a linear problem) far below the runs' tolerance.
  apps::RunConfig tight = cfg;
  tight.solver.tolerance = 1e-13;
  tight.solver.max_iterations = std::max(cfg.solver.max_iterations, 1000);
  parallel::Handle<Vec> reference;
  CMG_PETSC_CALL(VecDuplicate(start, reference.out()));
  CMG_PETSC_CALL(VecCopy(start, reference));
  apps::Json ref_report = apps::Json::object();
  const std::string ref_solver = cfg.constrained() ? "tnnmg" : "mg-cg";
  const mpi::SolverOutcome ref = mpi::run_solver(ref_solver, tight, h, p, reference, true, ref_report);
  if (!ref.converged)
    throw std::runtime_error(fmt::format("the reference solve ({} to 1e-13) did not converge after {} iterations",
                                         ref_solver, ref.iterations));
  mpi::check_unconstrained_contact_nodes(cfg, h, p, reference);

  apps::Json report = apps::Json::object();
  report["parameters"] = cfg.file;
  report["problem"] = cfg.problem;
  report["ranks"] = ranks;
  report["level"] = p.level + h.replicated_refinements();
  report["dofs"] = h.finest().n_global_nodes * p.sys.block_size;
  report["tolerance"] = cfg.solver.tolerance;
  report["reference"] = ref_solver + " to 1e-13";
  report["reference_energy"] = mpi::physical_energy(p, reference);
  report["solvers"] = apps::Json::array();
  bool all_converged = true;
  std::ostringstream table;
  table << fmt::format("{:<14} {:>6} {:>10} {:>10} {:>10} {:>22} {:>11} {:>12}\n", "solver", "iters", "setup s",
                       "solve s", "total s", "energy", "difference", "MB sent");
  for (const std::string& type : solvers) {
    parallel::Handle<Vec> x;
    CMG_PETSC_CALL(VecDuplicate(start, x.out()));
    CMG_PETSC_CALL(VecCopy(start, x));
    apps::Json row = apps::Json::object();
    row["solver"] = type;
    const mpi::SolverOutcome s = mpi::run_solver(type, cfg, h, p, x, true, row);
    all_converged = all_converged && s.converged;
    mpi::report_contact(h, p, x, row);
    const double energy = mpi::physical_energy(p, x);
    const double difference = energy_norm_difference(p.sys.A, x, reference);
    row["converged"] = s.converged;
    row["iterations"] = s.iterations;
    row["energy"] = energy;
    row["energy_norm_difference"] = difference;
    row["time_setup"] = s.setup_seconds;
    row["time_solve"] = s.solve_seconds;
    row["time_total"] = s.setup_seconds + s.solve_seconds;
    const double mb = row.has("communication") ? row.at("communication").at("bytes_sent").number() / 1e6 : 0.0;
    table << fmt::format("{:<14} {:>6} {:>10.3f} {:>10.3f} {:>10.3f} {:>22.14e} {:>11.2e} {:>12.2f}{}\n", type,
                         s.iterations, s.setup_seconds, s.solve_seconds, s.setup_seconds + s.solve_seconds, energy,
                         difference, mb, s.converged ? "" : "  did NOT converge");
    report["solvers"].push_back(row);
  }
  report["time_total"] = mpi::max_over_ranks(MPI_Wtime() - t0);
  if (rank != 0) return all_converged ? 0 : 1;
  fmt::print(
      "contactmg-mpi compare: {} on {} rank(s), level {} ({} dofs), solver.tolerance = {:g}; difference = "
      "‖x − x_ref‖_A / ‖x_ref‖_A, x_ref by {} to 1e-13\n{}",
      cfg.file, ranks, p.level + h.replicated_refinements(), h.finest().n_global_nodes * p.sys.block_size,
      cfg.solver.tolerance, ref_solver, table.str());
  write_report(report, o.json_report);
  return all_converged ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"contactmg-mpi: contactmg run and compare on a distributed hierarchy (mpiexec -n N contactmg-mpi ...)"};
  app.require_subcommand(1);
  Options o;
  std::string solver_list;
  auto* run_cmd = app.add_subcommand("run", "solve the problem described by a parameter file");
  auto* compare_cmd = app.add_subcommand("compare", "every parallel solver on the finest level of one problem");
  auto* bench_cmd = app.add_subcommand("bench", "contactmg bench's fixed set, as far as it runs in parallel");
  bench_cmd->add_flag("--quick", o.quick, "small versions of the cases (seconds)");
  bench_cmd->add_option("--output", o.bench_output, "the JSON file (rank 0)");
  bench_cmd->add_option("--data", o.data_directory, "the folder of the shipped parameter files");
  bench_cmd->add_option("--set", o.overrides, "override a parameter of every case: section.key=value")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  for (CLI::App* cmd : {run_cmd, compare_cmd}) {
    cmd->add_option("parameters", o.parameter_file, "TOML parameter file")->required();
    cmd->add_option("--set", o.overrides, "override a parameter: section.key=value")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--json", o.json_report, "write the JSON report to this file (rank 0)");
  }
  run_cmd->add_flag("--quiet,-q", o.quiet, "no iteration table");
  run_cmd->add_option("--output", o.output_directory, "output directory (HDF5/XDMF, written collectively)");
  compare_cmd->add_option("--solvers", solver_list,
                          "comma-separated solvers (default: all parallel ones: tnnmg,mmg,pdas-mg,pdas-cholmod,"
                          "petsc-rsls,petsc-ssls; mg,mg-cg for linear problems)");
  CLI11_PARSE(app, argc, argv);
  for (std::size_t at = 0; !solver_list.empty();) {
    const std::size_t comma = solver_list.find(',', at);
    o.solvers.push_back(solver_list.substr(at, comma - at));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }

  if (!cmg::parallel::initialize_petsc(argv[0])) return 3;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  int status = 0;
  std::string message;
  try {
    status = compare_cmd->parsed() ? compare(o, rank, ranks)
             : bench_cmd->parsed() ? bench(o, rank, ranks)
                                   : run(o, rank, ranks);
  } catch (const mpi::ReportedInputError&) {
    status = 2;
  } catch (const InputError& e) {
    status = 2;
    message = e.what();
  } catch (const std::exception& e) {
    status = 3;
    message = e.what();
  }
  if (!message.empty()) {
    // Bad input fails on every rank alike: rank 0 says it once. Any other
    // error may be one rank's alone, and the others may wait for it in a
    // collective: that rank says it with its number and ends the run.
    if (status == 2 && rank == 0) fmt::print(stderr, "contactmg-mpi: error: {}\n", message);
    if (status == 3) fmt::print(stderr, "contactmg-mpi: rank {} of {}: error: {}\n", rank, ranks, message);
    std::fflush(stderr);
    if (status == 3) MPI_Abort(MPI_COMM_WORLD, status);
  }
  PetscFinalize();
  return status;
}
