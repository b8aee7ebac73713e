// contactmg-mpi: `contactmg run` on a distributed hierarchy, from the same
// parameter files (issue "MPI", first part):
//
//   mpiexec -n 4 contactmg-mpi run PARAMS.toml [--set section.key=value ...] [--json REPORT.json] [-q]
//
// What runs in parallel so far: problem.type = elasticity | laplace with
// solver.type = mg | mg-cg (PCMG on ContactMG's prolongations,
// parallel/distributed_multigrid.hh), and the scalar obstacle problem
// (obstacle.lower / obstacle.upper) with solver.type = tnnmg
// (parallel/distributed_tnnmg.hh), and Signorini contact with a rigid
// obstacle (rotated frames, TNNMG); on the finest level or on all levels,
// nested or not (solver.levels, solver.nested). Everything else (mortar
// pairs, large deformations, the discretization stop, solution files) is
// refused with a message naming the key, not ignored.
//
// Exit status as contactmg's: 0 success, 1 the solver did not converge,
// 2 bad input, 3 other errors. An error on one rank ends the whole run
// (MPI_Abort) after that rank printed it with its number.
#include <fmt/format.h>
#include <mpi.h>
#include <petscsys.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "apps/constrained_solve.hh"
#include "apps/json.hh"
#include "apps/mesh_input.hh"
#include "apps/parameters.hh"
#include "apps/problem_data.hh"
#include "apps/run_config.hh"
#include "contact/assembly.hh"
#include "contact/signorini.hh"
#include "grid/gmsh_reader.hh"
#include "parallel/distributed_multigrid.hh"
#include "parallel/distributed_tnnmg.hh"
#include "parallel/distributed_vi.hh"
#include "parallel/petsc_handle.hh"

namespace {

using namespace cmg;
using apps::InputError;

/// Bad input, already reported: all ranks throw this after agreeing that
/// some rank found it.
struct ReportedInputError : InputError {
  ReportedInputError() : InputError("") {}
};

/// Collective: throws ReportedInputError on every rank if `message` is set
/// on any. Every rank reads the parameter file and the mesh itself, and some
/// input depends on a rank's nodes, so an error may be any number of ranks'
/// own: the lowest such rank prints it, naming itself unless all ranks
/// found an error (a file missing on some ranks' file system, bounds that
/// cross on some ranks' nodes) — no rank is left waiting in a collective.
void agree_on_input_error(const std::string& message) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  int mine[2] = {message.empty() ? ranks : rank, message.empty() ? 0 : 1}, lowest = ranks, count = 0;
  MPI_Allreduce(&mine[0], &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(&mine[1], &count, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  if (count == 0) return;
  if (rank == lowest) {
    if (count == ranks)
      fmt::print(stderr, "contactmg-mpi: error: {}\n", message);
    else
      fmt::print(stderr, "contactmg-mpi: rank {} of {} ({} of the ranks found an error): error: {}\n", rank, ranks,
                 count, message);
  }
  throw ReportedInputError();
}

struct Options {
  std::string parameter_file, json_report;
  std::vector<std::string> overrides;
  bool quiet = false;
};

/// What the parallel path cannot do yet, as an InputError naming the key.
void check_supported(const apps::RunConfig& c) {
  auto refuse = [&](const std::string& what) {
    throw InputError(fmt::format("{}: {} is not available in contactmg-mpi yet (run it with contactmg)", c.file, what));
  };
  if (c.problem != "elasticity" && c.problem != "laplace" && c.problem != "obstacle" && c.problem != "signorini")
    refuse(fmt::format("problem.type = \"{}\"", c.problem));
  if (!c.contact.pairs.empty()) refuse("[[contact.pair]]");
  if (c.problem == "signorini" && !c.has_obstacle()) refuse("signorini without a rigid obstacle");
  if (c.large_deformation()) refuse("a material model other than linear");
  if (c.solver.discretization_stop) refuse("solver.tolerance = \"discretization\"");
  const bool obstacle = c.constrained();
  if (obstacle && c.solver.type != "tnnmg" && c.solver.type != "petsc-rsls" && c.solver.type != "petsc-ssls")
    refuse(fmt::format("solver.type = \"{}\" for a constrained problem", c.solver.type));
  if (!obstacle && c.solver.type != "mg" && c.solver.type != "mg-cg")
    refuse(fmt::format("solver.type = \"{}\"", c.solver.type));
  if (c.solver.pre_smoothing != c.solver.post_smoothing)
    refuse("solver.pre_smoothing different from solver.post_smoothing");
  if (c.solver.smoother != "symmetric") refuse(fmt::format("solver.smoother = \"{}\"", c.solver.smoother));
  if (c.write_output)
    throw InputError(c.file + ": contactmg-mpi writes no solution files yet: set output.write = false");
}

double max_over_ranks(double t) {
  double out = t;
  MPI_Allreduce(&t, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

/// The solve's communication (all ranks) in the report, per iteration too.
void report_communication(apps::Json& report, const parallel::CommunicationCount& mine, int iterations) {
  const parallel::CommunicationCount all = mine.total(MPI_COMM_WORLD);
  apps::Json c = apps::Json::object();
  c["bytes_sent"] = all.bytes_sent;
  c["messages_sent"] = all.messages_sent;
  c["reductions"] = all.reductions;
  const double per = iterations > 0 ? 1.0 / iterations : 0.0;
  c["bytes_sent_per_iteration"] = all.bytes_sent * per;
  c["messages_sent_per_iteration"] = all.messages_sent * per;
  c["reductions_per_iteration"] = all.reductions * per;
  report["communication"] = std::move(c);
}

/// One solved level: its report entry and its solution in global
/// coordinates (owned dofs), the start of the next level when nested.
struct LevelOutcome {
  apps::Json report = apps::Json::object();
  parallel::Handle<Vec> u;
  bool converged = false;
};

/// Per owned node its frame Q (9 numbers, identity where not rotated).
std::vector<double> owned_frames(const contact::SignoriniContact& sc, int n_owned) {
  std::vector<double> frames(static_cast<std::size_t>(n_owned) * 9, 0.0);
  for (int v = 0; v < n_owned; ++v)
    for (int k = 0; k < 3; ++k) frames[static_cast<std::size_t>(v) * 9 + 4 * k] = 1.0;
  for (const contact::ContactNode& c : sc.nodes())
    if (c.node < n_owned && c.rotated)
      std::copy(c.frame.begin(), c.frame.end(), frames.begin() + static_cast<long>(c.node) * 9);
  return frames;
}

/// y = Q x (to_global) or y = Qᵀ x per owned node, in place.
void rotate(Vec x, const std::vector<double>& frames, int d, bool to_global) {
  if (frames.empty()) return;
  PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArray(x, &a));
  for (std::size_t v = 0; v < frames.size() / 9; ++v) {
    const double* Q = frames.data() + 9 * v;
    double in[3] = {0, 0, 0}, out[3] = {0, 0, 0};
    for (int k = 0; k < d; ++k) in[k] = a[v * d + k];
    for (int r = 0; r < d; ++r)
      for (int c = 0; c < d; ++c) out[r] += (to_global ? Q[3 * r + c] : Q[3 * c + r]) * in[c];
    for (int k = 0; k < d; ++k) a[v * d + k] = out[k];
  }
  CMG_PETSC_CALL(VecRestoreArray(x, &a));
}

LevelOutcome solve_level(const apps::RunConfig& cfg, const apps::ProblemData& data,
                         const parallel::DistributedGridHierarchy& h, int level, const LevelOutcome* previous,
                         bool quiet, int rank) {
  const parallel::DistributedLevel& fine = h.level(level);
  double t = MPI_Wtime();
  const int d = data.block_size;
  const long owned = static_cast<long>(fine.n_owned_nodes) * d;
  contact::LinearSystem local =
      data.elastic
          ? contact::assemble_elasticity(fine.mesh, data.elastic_materials, data.body_force, data.conditions, nullptr,
                                         owned)
          : contact::assemble_laplace(fine.mesh, data.conductivity, data.source, data.conditions, nullptr, owned);
  // Signorini: the rotated frames and bounds of the rank's contact nodes
  // (contact/signorini.hh on the local mesh: exact for the owned rows and
  // their columns, whose boundary facets the ghost layers hold).
  std::optional<contact::SignoriniContact> signorini;
  solver::Vector local_lower, local_upper;
  if (cfg.problem == "signorini") {
    const std::shared_ptr<const contact::Obstacle> rigid = apps::make_obstacle(cfg);
    contact::SignoriniOptions so;
    so.search_distance = cfg.contact.search_distance;
    so.allow_initial_penetration = cfg.obstacle.allow_initial_penetration;
    std::string bad;
    try {
      signorini.emplace(fine.mesh, cfg.contact.boundaries, *rigid, local.fixed, d, so);
    } catch (const std::runtime_error& e) {  // data errors (penetration, Dirichlet/rotation): this rank's nodes
      bad = fmt::format("{}: {}", cfg.file, e.what());
    }
    agree_on_input_error(bad);
    signorini->bounds(local.fixed, local.dirichlet_values, local_lower, local_upper);
    signorini->rotate_system(local.A, local.b);
  }
  parallel::DistributedLinearSystem sys = parallel::distribute(h, level, local);
  if (signorini && signorini->n_rotated() > 0) sys.frames = owned_frames(*signorini, fine.n_owned_nodes);
  contact::LinearSystem().swap(local);
  const double t_assembly = max_over_ranks(MPI_Wtime() - t);

  // The start: the prolongated coarser solution (nested iteration: P in
  // global coordinates, then into this level's frames), or zero; the fixed
  // dofs get their values.
  parallel::Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(sys.b, x.out()));
  if (previous) {
    const parallel::Handle<Mat> P = parallel::distributed_prolongation(h, level, d);
    CMG_PETSC_CALL(MatMult(P, previous->u, x));
    rotate(x, sys.frames, d, false);
  } else {
    CMG_PETSC_CALL(VecSet(x, 0.0));
  }
  PetscScalar* xa = nullptr;
  const PetscScalar* ba = nullptr;
  CMG_PETSC_CALL(VecGetArray(x, &xa));
  CMG_PETSC_CALL(VecGetArrayRead(sys.b, &ba));
  for (long i = 0; i < owned; ++i)
    if (sys.fixed[i]) xa[i] = ba[i];
  CMG_PETSC_CALL(VecRestoreArrayRead(sys.b, &ba));
  CMG_PETSC_CALL(VecRestoreArray(x, &xa));

  LevelOutcome out;
  apps::Json& report = out.report;
  report["level"] = level + h.replicated_refinements();
  report["dofs"] = fine.n_global_nodes * d;
  int iterations = 0;
  double t_setup = 0, t_solve = 0;
  apps::Json history = apps::Json::array();
  if (!cfg.constrained()) {
    parallel::DistributedMultigridOptions mo;
    mo.cg = cfg.solver.type == "mg-cg";
    mo.smoothing = cfg.solver.pre_smoothing;
    mo.cycle_gamma = cfg.solver.cycle == "W" ? 2 : 1;
    mo.tolerance = cfg.solver.tolerance;
    mo.max_iterations = cfg.solver.max_iterations;
    t = MPI_Wtime();
    const parallel::DistributedMultigridSolver mg(h, sys, mo, level);
    t_setup = max_over_ranks(MPI_Wtime() - t);
    const parallel::DistributedSolveResult r = mg.solve(x);
    t_solve = max_over_ranks(r.solve_seconds);
    out.converged = r.converged;
    iterations = r.iterations;
    for (double v : r.residual_norms) history.push_back(v);
    report["residual_history"] = std::move(history);
    report["stop_reason"] = r.reason;
    report_communication(report, r.communication, r.iterations);
  } else {
    std::vector<double> lower(owned), upper(owned);
    const std::optional<contact::Expression> lo =
        cfg.obstacle.lower ? std::optional(apps::to_expression(*cfg.obstacle.lower)) : std::nullopt;
    const std::optional<contact::Expression> hi =
        cfg.obstacle.upper ? std::optional(apps::to_expression(*cfg.obstacle.upper)) : std::nullopt;
    if (cfg.problem == "obstacle" && !lo && !hi)
      throw InputError(cfg.file + ": an obstacle problem needs obstacle.lower or obstacle.upper");
    CMG_PETSC_CALL(VecGetArray(x, &xa));
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::string bad;
    for (long i = 0; i < owned && bad.empty(); ++i) {
      const grid::Point& p = fine.mesh.nodes[i / d];
      if (signorini) {
        lower[i] = local_lower[i];
        upper[i] = local_upper[i];
      } else {
        lower[i] = sys.fixed[i] ? xa[i] : (lo ? (*lo)(p[0], p[1], p[2]) : -inf);
        upper[i] = sys.fixed[i] ? xa[i] : (hi ? (*hi)(p[0], p[1], p[2]) : inf);
      }
      if (!(lower[i] <= upper[i]))  // NaN too
        bad = fmt::format("{}: obstacle.lower = {} is not ≤ obstacle.upper = {} at ({}, {}, {}){}", cfg.file, lower[i],
                          upper[i], p[0], p[1], p[2],
                          sys.fixed[i] ? " (a Dirichlet node: its value must lie between them)" : "");
    }
    CMG_PETSC_CALL(VecRestoreArray(x, &xa));
    agree_on_input_error(bad);
    parallel::DistributedTnnmgResult r;
    if (cfg.solver.type != "tnnmg") {  // PETSc's VI Newton methods, the same stop criterion
      parallel::DistributedViOptions vo;
      vo.method = cfg.solver.type == "petsc-ssls" ? parallel::VariationalInequalityMethod::ssls
                                                  : parallel::VariationalInequalityMethod::rsls;
      vo.tolerance = cfg.solver.tolerance;
      vo.max_iterations = cfg.solver.max_iterations;
      t = MPI_Wtime();
      const parallel::DistributedViResult v = parallel::solve_variational_inequality(sys, lower, upper, x, vo);
      t_solve = max_over_ranks(MPI_Wtime() - t);
      r.converged = v.converged;
      r.iterations = v.iterations;
      r.corrections = v.corrections;
      r.energies = v.energies;
      r.active.assign(v.corrections.size(), 0);
      r.communication = v.communication;
      report["linear_iterations"] = v.linear_iterations;
      report["stop_reason"] = v.reason;
    }
    parallel::DistributedTnnmgOptions to;
    to.cycle_smoothing = cfg.solver.pre_smoothing;
    to.cycle_gamma = cfg.solver.cycle == "W" ? 2 : 1;
    to.tolerance = cfg.solver.tolerance;
    to.max_iterations = cfg.solver.max_iterations;
    to.relative_to_iterate = true;  // contactmg run's criterion (contact::ContactSolveOptions)
    if (cfg.solver.type == "tnnmg") {
      t = MPI_Wtime();
      parallel::DistributedTnnmg tnnmg(h, sys, lower, upper, to, level);
      t_setup = max_over_ranks(MPI_Wtime() - t);
      t = MPI_Wtime();
      r = tnnmg.solve(x);  // projects the start onto the box first
      t_solve = max_over_ranks(MPI_Wtime() - t);
    }
    out.converged = r.converged;
    iterations = r.iterations;
    for (std::size_t k = 0; k < r.corrections.size(); ++k) {
      apps::Json row = apps::Json::object();
      row["iteration"] = static_cast<long>(k + 1);
      row["correction"] = r.corrections[k];
      row["energy"] = r.energies[k + 1];
      row["frozen"] = r.active[k];
      history.push_back(std::move(row));
    }
    report["history"] = std::move(history);
    report["energy_increases"] = r.energy_increases;
    report["truncation_updates"] = r.truncation_updates;
    report_communication(report, r.communication, r.iterations);
    report["active_dofs"] = r.active.empty() ? 0L : r.active.back();
    report["tnnmg_phases"] = apps::Json::object();
    report["tnnmg_phases"]["smoothing"] = max_over_ranks(r.smoothing_seconds);
    report["tnnmg_phases"]["truncation"] = max_over_ranks(r.truncation_seconds);
    report["tnnmg_phases"]["linear"] = max_over_ranks(r.linear_seconds);
    report["tnnmg_phases"]["line_search"] = max_over_ranks(r.line_search_seconds);
    if (rank == 0 && !quiet)
      for (std::size_t k = 0; k < r.corrections.size(); ++k)
        fmt::print("   {:4d}   {:12.6e}   {:20.12e} {:8d}\n", k + 1, r.corrections[k], r.energies[k + 1], r.active[k]);
    if (signorini) {
      // The force on the body, Σ −Q r̃ over the owned contact nodes' free
      // dofs (r̃ = b̃ − Ãx̃, contact/signorini.hh), summed over the ranks.
      parallel::Handle<Vec> res;
      CMG_PETSC_CALL(VecDuplicate(x, res.out()));
      CMG_PETSC_CALL(MatMult(sys.A, x, res));
      CMG_PETSC_CALL(VecAYPX(res, -1.0, sys.b));
      const PetscScalar *ra = nullptr, *xr = nullptr;
      CMG_PETSC_CALL(VecGetArrayRead(res, &ra));
      CMG_PETSC_CALL(VecGetArrayRead(x, &xr));
      double force[3] = {0, 0, 0}, total[3] = {0, 0, 0};
      long touching = 0, all_touching = 0;
      for (const contact::ContactNode& c : signorini->nodes()) {
        if (c.node >= fine.n_owned_nodes) continue;
        double rl[3] = {0, 0, 0};
        for (int k = 0; k < d; ++k)
          if (!sys.fixed[static_cast<std::size_t>(c.node) * d + k]) rl[k] = ra[c.node * d + k];
        for (int a = 0; a < d; ++a)
          force[a] -=
              c.rotated ? c.frame[3 * a] * rl[0] + c.frame[3 * a + 1] * rl[1] + c.frame[3 * a + 2] * rl[2] : rl[a];
        const long i = static_cast<long>(c.node) * d + (c.rotated ? 0 : c.component);
        touching += !sys.fixed[i] && (xr[i] == lower[i] || xr[i] == upper[i]);
      }
      CMG_PETSC_CALL(VecRestoreArrayRead(x, &xr));
      CMG_PETSC_CALL(VecRestoreArrayRead(res, &ra));
      MPI_Allreduce(force, total, 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
      MPI_Allreduce(&touching, &all_touching, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
      apps::Json f = apps::Json::array();
      for (double v : total) f.push_back(v);
      report["contact_force"] = std::move(f);
      report["active_nodes"] = all_touching;
    }
  }
  // The physical energy ½uᵀKu − fᵀu = ½xᵀAx − bᵀx + the Dirichlet offset
  // (each rank's share from its owned rows; Tᵀ A T leaves it unchanged).
  parallel::Handle<Vec> Ax;
  CMG_PETSC_CALL(VecDuplicate(x, Ax.out()));
  CMG_PETSC_CALL(MatMult(sys.A, x, Ax));
  PetscScalar xAx = 0, bx = 0;
  CMG_PETSC_CALL(VecDot(x, Ax, &xAx));
  CMG_PETSC_CALL(VecDot(sys.b, x, &bx));
  double offset = 0.0;
  MPI_Allreduce(&sys.energy_offset, &offset, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  const double energy = 0.5 * xAx - bx + offset;
  report["energy"] = energy;
  report["iterations"] = iterations;
  report["converged"] = out.converged;
  std::vector<long> per_rank(h.n_ranks());
  MPI_Gather(&owned, 1, MPI_LONG, per_rank.data(), 1, MPI_LONG, 0, MPI_COMM_WORLD);
  apps::Json owned_dofs = apps::Json::array();
  for (long v : per_rank) owned_dofs.push_back(v);
  report["owned_dofs_per_rank"] = std::move(owned_dofs);
  report["time_assembly"] = t_assembly;
  report["time_setup"] = t_setup;
  report["time_solve"] = t_solve;
  if (rank == 0)
    fmt::print(
        "contactmg-mpi: level {} ({} dofs, {} ranks): {} {} after {} iterations, energy {:.12e}; "
        "assembly {:.2f} s, setup {:.2f} s, solve {:.2f} s\n",
        level + h.replicated_refinements(), fine.n_global_nodes * d, h.n_ranks(), cfg.solver.type,
        out.converged ? "converged" : "did NOT converge", iterations, energy, t_assembly, t_setup, t_solve);
  rotate(x, sys.frames, d, true);  // the solution in global coordinates
  out.u = std::move(x);
  return out;
}

int run(const Options& o, int rank, int ranks) {
  // The input, read on every rank, its errors agreed on collectively.
  const double t0 = MPI_Wtime();
  apps::RunConfig cfg;
  grid::LoadedMesh loaded;
  apps::ProblemData data;
  std::string bad;
  try {
    cfg = apps::read_run_config(o.parameter_file, o.overrides);
    check_supported(cfg);
    loaded = apps::load_run_mesh(cfg);
    apps::check_ambiguous_names(cfg, loaded.mesh);
    data = apps::resolve_problem(cfg, loaded.mesh, apps::body_materials(cfg, loaded.mesh));
  } catch (const InputError& e) {
    bad = e.what();
  }
  agree_on_input_error(bad);
  const double t_mesh = max_over_ranks(MPI_Wtime() - t0);

  double t = MPI_Wtime();
  std::optional<parallel::DistributedGridHierarchy> hierarchy;
  try {  // more ranks than cells, even after the allowed refinements: the same on every rank
    hierarchy.emplace(MPI_COMM_WORLD, loaded.mesh, cfg.levels, loaded.projector.get(),
                      cfg.tet_refinement == "bey" ? grid::TetRefinement::bey : grid::TetRefinement::shortest_diagonal);
  } catch (const std::invalid_argument& e) {
    throw InputError(
        fmt::format("{}: {} (mesh.levels = {} allows that many refinements before partitioning; use "
                    "fewer ranks or a finer mesh)",
                    cfg.file, e.what(), cfg.levels));
  }
  const parallel::DistributedGridHierarchy& h = *hierarchy;
  const double t_hierarchy = max_over_ranks(MPI_Wtime() - t);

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
    LevelOutcome lo = solve_level(cfg, data, h, l, cfg.solver.nested && last ? &*last : nullptr, o.quiet, rank);
    all_converged = all_converged && lo.converged;
    report["levels"].push_back(lo.report);
    last = std::move(lo);
  }
  // The finest level's results at the top, as contactmg's result.
  for (const char* key : {"level", "dofs", "energy", "iterations", "converged", "contact_force", "active_nodes",
                          "active_dofs", "energy_increases", "owned_dofs_per_rank"})
    if (last->report.has(key)) report[key] = last->report.at(key);
  const double t_total = max_over_ranks(MPI_Wtime() - t0);
  report["time_mesh"] = t_mesh;
  report["time_hierarchy"] = t_hierarchy;
  report["time_total"] = t_total;
  if (rank != 0) return all_converged ? 0 : 1;
  fmt::print("contactmg-mpi: {} on {} rank(s): mesh {:.2f} s, hierarchy {:.2f} s, total {:.2f} s{}\n", cfg.problem,
             ranks, t_mesh, t_hierarchy, t_total, all_converged ? "" : "; a level did NOT converge");
  if (!o.json_report.empty()) {
    // Under a temporary name, renamed when complete: a run that dies
    // (a killed rank ends them all) leaves no report that looks finished.
    const std::string partial = o.json_report + ".partial";
    {
      std::ofstream out(partial);
      out << report.dump() << "\n";
      out.close();
      if (!out) throw std::runtime_error("cannot write " + partial);
    }
    if (std::rename(partial.c_str(), o.json_report.c_str()) != 0)
      throw std::runtime_error("cannot rename " + partial + " to " + o.json_report);
  }
  return all_converged ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"contactmg-mpi: contactmg run on a distributed hierarchy (mpiexec -n N contactmg-mpi run ...)"};
  app.require_subcommand(1);
  Options o;
  auto* run_cmd = app.add_subcommand("run", "solve the problem described by a parameter file");
  run_cmd->add_option("parameters", o.parameter_file, "TOML parameter file")->required();
  run_cmd->add_option("--set", o.overrides, "override a parameter: section.key=value")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  run_cmd->add_option("--json", o.json_report, "write the JSON report to this file (rank 0)");
  run_cmd->add_flag("--quiet,-q", o.quiet, "no iteration table");
  CLI11_PARSE(app, argc, argv);

  if (!cmg::parallel::initialize_petsc(argv[0])) return 3;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  int status = 0;
  std::string message;
  try {
    status = run(o, rank, ranks);
  } catch (const ReportedInputError&) {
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
