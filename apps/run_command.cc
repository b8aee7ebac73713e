#include "apps/run_command.hh"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "apps/constrained_solve.hh"
#include "apps/hertz_report.hh"
#include "apps/json.hh"
#include "apps/large_deformation_run.hh"
#include "apps/memory.hh"
#include "apps/mesh_input.hh"
#include "apps/output_paths.hh"
#include "apps/output_set.hh"
#include "apps/parameters.hh"
#include "apps/problem_data.hh"
#include "apps/resource_limits.hh"
#include "apps/run_config.hh"
#include "apps/run_output.hh"
#include "apps/solution_file.hh"
#include "apps/xdmf_writer.hh"
#include "contact/assembly.hh"
#include "contact/rigid_modes.hh"
#include "grid/bodies.hh"
#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"
#include "solver/block_diagonal.hh"
#include "solver/block_structure.hh"
#include "solver/gauss_seidel.hh"
#include "solver/linear_solver.hh"
#include "solver/operator.hh"
#include "solver/timer.hh"

namespace cmg::apps {
namespace {

using solver::Clock;
using solver::seconds_since;

/// Time of one product with A, the solvers' kernel (best of a few, so that
/// a noisy machine does not inflate it).
double time_matvec(const solver::Matrix& A) {
  solver::Vector x = solver::Vector::Ones(A.cols()), y(A.rows());
  double best = 1e300;
  for (int k = 0; k < 5; ++k) {
    auto t0 = Clock::now();
    solver::multiply(A, x, y);
    best = std::min(best, seconds_since(t0));
    x[0] += 1e-3 * y[0];  // keep the product from being optimised away
  }
  return best;
}

/// Time of one forward block Gauß–Seidel pass over A, the smoothers' kernel
/// (best of three; its block diagonal built outside the timing). 0 if A's
/// diagonal blocks are not positive definite (a matrix the smoothers would
/// refuse too; the solver then says why).
double time_sweep(const solver::Matrix& A, int block_size) {
  try {
    const solver::BlockDiagonal D(A, block_size);
    const solver::Vector b = solver::Vector::Zero(A.rows());
    solver::Vector x = solver::Vector::Ones(A.cols());
    double best = 1e300;
    for (int k = 0; k < 3; ++k) {
      auto t0 = Clock::now();
      solver::block_gauss_seidel_sweep(block_size, A, b, x, D, nullptr, solver::SweepDirection::forward);
      best = std::min(best, seconds_since(t0));
    }
    return best;
  } catch (const std::runtime_error&) {
    return 0.0;
  }
}

/// One line of the iteration table (with its header before the first).
void print_row(const solver::IterationRecord& r, const char* what, bool constrained, bool header) {
  if (constrained) {
    if (header)
      std::printf(
          "   iter   %-14s rate    %-20s active  changes\n   ----   ------------   -----   %-20s ------  -------\n",
          what, "energy", "--------------------");
    std::printf("   %4d   %12.6e   %5.3f   %20.12e %6ld  %7ld\n", r.iteration, r.norm, r.rate, r.energy, r.active,
                r.active_changes);
  } else {
    if (header) std::printf("   iter   %-14s rate\n   ----   %-14s -----\n", what, "------------");
    std::printf("   %4d   %12.6e   %5.3f\n", r.iteration, r.norm, r.rate);
  }
  std::fflush(stdout);
}

std::vector<int> levels_to_solve(const RunConfig& cfg, const grid::GridHierarchy& hierarchy) {
  std::vector<int> levels;
  if (cfg.solver.levels == "all" && hierarchy.n_levels() > 1)
    for (int l = std::min(cfg.solver.first_level, hierarchy.n_levels() - 1); l < hierarchy.n_levels(); ++l)
      levels.push_back(l);
  else
    levels.push_back(hierarchy.n_levels() - 1);
  return levels;
}

/// The report's description of the problem (before the levels).
Json report_header(const RunConfig& cfg, const grid::GridHierarchy& hierarchy, int finest_solved) {
  Json report = Json::object();
  report["parameters"] = cfg.file;
  report["problem"] = cfg.problem;
  report["dimension"] = hierarchy.finest().dim;
  report["mesh"] = cfg.mesh_file;
  report["cell_type"] = grid::name(hierarchy.finest().cell_type);
  if (!hierarchy.finest().bodies.empty()) {
    // Sizes on the finest solved level, the one the results belong to.
    const grid::Mesh& m = hierarchy.level(finest_solved);
    report["bodies"] = Json::array();
    for (int b = 0; b < m.n_bodies(); ++b) {
      const grid::BodyPart part = grid::body_part(m, b);
      Json bj = Json::object();
      bj["name"] = m.bodies[b].name;
      bj["file"] = m.bodies[b].source;
      bj["nodes"] = static_cast<long>(part.nodes.size());
      bj["cells"] = static_cast<long>(part.cells.size());
      report["bodies"].push_back(std::move(bj));
    }
  }
  report["levels"] = Json::array();
  return report;
}

/// What one solved level gives the rest of the run.
struct LevelRun {
  solver::SolveResult result;
  solver::Vector x;  ///< global coordinates
  double energy = 0.0, t_setup = 0.0, t_solve = 0.0;
  long matrix_nonzeros = 0;  ///< of the matrix the solver saw
};

/// A run without constraints: mg, mg-cg or direct on the assembled system.
LevelRun solve_linear_level(const RunConfig& cfg, const grid::GridHierarchy& hierarchy, int level,
                            const contact::LinearSystem& sys, solver::Vector x, const LevelRun* previous,
                            int previous_level, const std::function<void(const solver::IterationRecord&)>& printer) {
  const int d = sys.block_size;
  if (cfg.solver.nested && previous) {  // the prolongated coarser solution
    solver::Vector v = previous->x;
    for (int k = previous_level + 1; k <= level; ++k) {
      solver::Vector w = solver::expand_blocks(hierarchy.prolongation(k), d) * v;
      v.swap(w);
    }
    for (long i = 0; i < x.size(); ++i)
      if (!sys.fixed[i]) x[i] = v[i];
  }
  solver::LinearSolveOptions lo;
  lo.max_iterations = cfg.solver.max_iterations;
  lo.tolerance = cfg.solver.tolerance;
  lo.multigrid.pre_smoothing = cfg.solver.pre_smoothing;
  lo.multigrid.post_smoothing = cfg.solver.post_smoothing;
  lo.multigrid.cycle_gamma = cfg.solver.cycle == "W" ? 2 : 1;
  lo.multigrid.smoother = cfg.solver.smoother == "forward"    ? solver::SweepDirection::forward
                          : cfg.solver.smoother == "backward" ? solver::SweepDirection::backward
                                                              : solver::SweepDirection::symmetric;
  lo.on_iteration = printer;
  const grid::Mesh& coarsest = hierarchy.level(0);
  if (cfg.solver.type != "direct" && cfg.solver.coarsest_dofs > 0 &&
      static_cast<long>(coarsest.n_nodes()) * d > cfg.solver.coarsest_dofs) {
    lo.multigrid.algebraic.max_coarsest_dofs = cfg.solver.coarsest_dofs;
    lo.multigrid.algebraic.near_null = std::make_shared<const Eigen::MatrixXd>(contact::rigid_modes(coarsest, d));
  }
  std::vector<solver::Matrix> prolongations;
  if (cfg.solver.type != "direct")
    for (int k = 1; k <= level; ++k) prolongations.push_back(solver::expand_blocks(hierarchy.prolongation(k), d));
  LevelRun run;
  solver::LinearSolveOutcome out;
  try {
    out = solver::solve_linear(cfg.solver.type, sys.A, sys.b, sys.fixed, std::move(prolongations), d, x, lo);
  } catch (const std::runtime_error& e) {
    if (cfg.solver.type != "direct") throw;
    throw InputError(fmt::format("{}: {}", cfg.file, e.what()));
  }
  run.result = out.result;
  run.t_setup = out.setup_seconds;
  run.t_solve = out.solve_seconds;
  run.energy = 0.5 * x.dot(sys.A * x) - sys.b.dot(x) + sys.energy_offset;
  run.matrix_nonzeros = static_cast<long>(sys.A.nonZeros());
  run.x = std::move(x);
  return run;
}

/// The report entries of a constrained level (and its extra lines).
void report_constrained(const RunConfig& cfg, const RunOptions& options, bool verbose, int level,
                        const ConstrainedLevel& cl, Json& lj) {
  const contact::Solution& sol = cl.solution;
  lj["active_dofs"] = sol.n_active;
  if (!cfg.contact.pairs.empty()) {
    lj["time_mortar"] = cl.setup.mortar_seconds;
    lj["time_mortar_coupling"] = cl.setup.coupling_seconds;
    if (verbose)
      for (const auto& m : cl.setup.mortar_summaries) std::printf("contactmg: %s\n", m.c_str());
    lj["solver_nonzeros"] = cl.solver_nonzeros;  // Tᵀ A T, rotated: the mortar fill-in
  }
  lj["energy_increases"] = sol.result.energy_increases;
  if (cl.linear_reference) {
    const contact::LinearReference& in = *cl.linear_reference;
    Json& lr = lj["linear_reference"];
    lr["iterations"] = in.result.iterations;
    lr["converged"] = in.result.converged;
    lr["rate"] = in.result.rate;
    lr["setup"] = in.setup_seconds;
    lr["solve"] = in.solve_seconds;
    lr["energy"] = in.energy;
    if (!options.quiet)
      std::printf("level %d: without contact, linear multigrid: %d iterations (rate %.3f), solve %.3f s\n", level,
                  in.result.iterations, in.result.rate, in.solve_seconds);
  }
  if (!sol.phase_seconds.empty()) {
    Json& ph = lj["tnnmg_phases"];
    for (const auto& [phase, seconds] : sol.phase_seconds) ph[phase] = seconds;
  }
  if (sol.contact) {
    lj["contact_nodes"] = sol.contact->n_contact_nodes;
    lj["active_nodes"] = sol.contact->n_active;
    lj["max_pressure"] = sol.contact->max_pressure;
    lj["contact_radius"] = sol.contact->contact_radius;
  }
}

/// Iterations, stop reason, rate and the histories of a level.
void report_history(const solver::SolveResult& result, Json& lj) {
  lj["iterations"] = result.iterations;
  lj["converged"] = result.converged;
  lj["reason"] = result.reason;
  lj["rate"] = result.rate;
  std::vector<double> hist, err_hist, active_hist, inner_hist;
  for (const auto& r : result.history) {
    hist.push_back(r.norm);
    if (r.error >= 0) err_hist.push_back(r.error);
    if (r.active >= 0) active_hist.push_back(static_cast<double>(r.active));
    if (r.inner_iterations >= 0) inner_hist.push_back(static_cast<double>(r.inner_iterations));
  }
  lj["history"] = Json(hist);
  if (!err_hist.empty()) lj["error_history"] = Json(err_hist);
  if (!active_hist.empty()) lj["active_history"] = Json(active_hist);
  if (!inner_hist.empty()) {
    lj["inner_history"] = Json(inner_hist);
    double total = 0;
    for (double v : inner_hist) total += v;
    lj["inner_iterations"] = total;
  }
}

/// Everything a run carries from level to level.
struct RunState {
  const RunConfig& cfg;
  const RunOptions& options;
  const ProblemData& data;
  const grid::GridHierarchy& hierarchy;
  std::shared_ptr<const contact::Obstacle> obstacle;
  bool verbose = true;
  std::map<int, solver::Vector> references, solutions;
  std::optional<LevelRun> last;
  int last_level = -1;
  std::optional<ConstrainedLevel> last_constrained;
  std::optional<contact::ContactState> last_contact;  ///< large deformation: at the last converged state
  bool load_step_files = false;                       ///< large deformation: the output is the load-step series
  int output_level = -1;  ///< the finest solved level: finish_run writes it, its sweep is timed
  std::string run_id;
  std::optional<OutputSet> output;                                 ///< created at the first file written
  double kernel_seconds = 0.0;                                     ///< timing the matvec and the sweep for the report
  std::map<int, std::uint64_t> reference_meshes, solution_meshes;  ///< mesh_fingerprint per level

  /// The run folder of the output set (created on first use).
  OutputSet& output_set() {
    if (!output) output.emplace(options.output_directory, cfg.output_name, run_id);
    return *output;
  }
  /// Writes one XDMF/HDF5 pair into the output set.
  void write_pair(const std::string& name, const grid::Mesh& mesh, const std::vector<Field>& fields, bool converged) {
    OutputSet& set = output_set();
    write_xdmf(set.folder(), name, mesh, fields, OutputMark{run_id, converged});
    set.add(name + ".h5");
    set.add(name + ".xdmf");
  }
};

contact::LinearSystem assemble_level(const RunState& st, const grid::Mesh& mesh, contact::AssemblyTiming& timing) {
  try {
    contact::LinearSystem sys =
        st.data.elastic
            ? contact::assemble_elasticity(mesh, st.data.elastic_materials, st.data.body_force, st.data.conditions,
                                           &timing)
            : contact::assemble_laplace(mesh, st.data.conductivity, st.data.source, st.data.conditions, &timing);
    // Constrained problems: ContactProblem checks, with the glued pairs.
    if (!st.cfg.constrained()) contact::check_rigid_modes_fixed(mesh, sys.fixed, st.data.block_size);
    return sys;
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: {}", st.cfg.file, e.what()));
  }
}

/// A level's times: the phases of assembly, set-up and solve, one matvec.
void report_times(double t_assembly, const contact::AssemblyTiming& assembly, const LevelRun& run, double t_matvec,
                  double t_sweep, Json& lj) {
  Json& tj = lj["time"];
  tj["assembly"] = t_assembly;
  tj["setup"] = run.t_setup;
  tj["solve"] = run.t_solve;
  tj["matvec"] = t_matvec;
  tj["sweep"] = t_sweep;
  // (after the writes through tj: a new key may move lj's members)
  Json& aj = lj["assembly_phases"];
  aj["pattern"] = assembly.pattern;
  aj["stiffness"] = assembly.stiffness;
  aj["loads"] = assembly.loads;
  aj["dirichlet"] = assembly.dirichlet;
}

/// ‖x − ref‖_A / ‖ref‖_A, the difference to a reference solution of the
/// level (--reference) in the energy norm of its (linear) stiffness.
double relative_reference_error(const RunConfig& cfg, int level, const solver::Vector& x, const solver::Vector& ref,
                                const solver::Matrix& A) {
  if (ref.size() != x.size())
    throw InputError(fmt::format("{}: the reference solution of level {} has {} values, the level {} dofs", cfg.file,
                                 level, ref.size(), x.size()));
  const solver::Vector e = x - ref;
  const double rn = std::sqrt(std::max(ref.dot(A * ref), 0.0));
  return std::sqrt(std::max(e.dot(A * e), 0.0)) / (rn > 0 ? rn : 1.0);
}

/// The name of the output files of `level`: NAME, or NAME_levelL with output.per_level.
std::string output_stem(const RunConfig& cfg, int level) {
  return cfg.output_per_level ? fmt::format("{}_level{}", cfg.output_name, level) : cfg.output_name;
}

/// A large-deformation level (a material model other than linear): the
/// load steps of apps/large_deformation_run.hh on the level's mesh; `sys`
/// (the linear assembly) gives the Dirichlet dofs for the rigid-mode check.
LevelRun solve_large_deformation_level(RunState& st, int level, const contact::LinearSystem& sys,
                                       const solver::Vector* ref, Json& lj) {
  const RunConfig& cfg = st.cfg;
  if (cfg.constrained()) {  // (assemble_level checks the others; contact holds no rigid mode: it is frictionless)
    try {
      contact::check_rigid_modes_fixed(st.hierarchy.level(level), sys.fixed, st.data.block_size);
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: {}", cfg.file, e.what()));
    }
  }
  // The load steps of the output level are written as they complete.
  std::optional<LoadStepFiles> files;
  if (cfg.write_output && level == st.output_level)
    files = LoadStepFiles{st.output_set().folder(), output_stem(cfg, level), st.run_id};
  LargeDeformationLevel ld = run_large_deformation_level(
      cfg, st.data, st.hierarchy, level, st.obstacle, st.options.quiet,
      {st.options.checkpoint_directory, st.options.restart_directory}, files ? &*files : nullptr, lj);
  for (const auto& f : ld.files) st.output_set().add(f);
  st.load_step_files = files.has_value();
  st.last_contact = std::move(ld.contact);
  lj["solver"] = cfg.solver.outer + "/" + ld.inner_solver;
  LevelRun run;
  run.result.converged = ld.result.converged;
  run.result.reason = ld.result.reason;
  run.result.iterations = static_cast<int>(ld.result.history.size());
  run.t_solve = ld.seconds;
  run.x = ld.result.u;
  run.energy = ld.result.steps.empty() ? 0.0 : ld.result.steps.back().energy;
  run.matrix_nonzeros = static_cast<long>(sys.A.nonZeros());
  // For `contactmg compare`: inner iterations, active nodes, and the
  // difference to a reference state in the energy norm of the linear
  // stiffness (the large-deformation energy has no norm of its own).
  long inner = 0;
  for (const auto& s : ld.result.steps) inner += s.inner_iterations;
  lj["inner_iterations"] = inner;
  lj["active_dofs"] = ld.result.steps.empty() ? 0 : ld.result.steps.back().active_nodes;
  if (ref) lj["reference_error"] = relative_reference_error(cfg, level, run.x, *ref, sys.A);
  return run;
}

/// A level with contact or bounds (linear material): solved from the last
/// constrained level's solution when nested; reported into lj.
LevelRun solve_contact_level(RunState& st, int level, contact::LinearSystem sys, const solver::Vector* ref,
                             const std::function<void(const solver::IterationRecord&)>& printer, Json& lj) {
  const RunConfig& cfg = st.cfg;
  const contact::Solution* start = cfg.solver.nested && st.last_constrained ? &st.last_constrained->solution : nullptr;
  ConstrainedLevel cl =
      solve_constrained_level(cfg, st.hierarchy, level, std::move(sys), st.obstacle, start, ref, printer);
  if (ref) lj["reference_error"] = cl.solution.reference_error;
  report_constrained(cfg, st.options, st.verbose, level, cl, lj);
  LevelRun run;
  run.result = cl.solution.result;
  run.t_setup = cl.t_setup;
  lj["setup_phases"]["constraints"] = cl.t_problem;
  lj["setup_phases"]["solver"] = cl.t_setup - cl.t_problem;
  run.t_solve = cl.solution.solve_seconds;
  run.x = cl.solution.u;
  run.energy = cl.solution.energy;
  run.matrix_nonzeros = cl.solver_nonzeros;
  st.last_constrained = std::move(cl);
  return run;
}

/// Assembles and solves one level; returns its report entry.
Json run_level(RunState& st, int level) {
  const RunConfig& cfg = st.cfg;
  const grid::Mesh& mesh = st.hierarchy.level(level);
  Json lj = Json::object();
  lj["level"] = level;
  auto t0 = Clock::now();
  contact::AssemblyTiming assembly_phases;
  contact::LinearSystem sys = assemble_level(st, mesh, assembly_phases);
  const double t_assembly = seconds_since(t0);
  const long n = sys.A.rows();
  lj["dofs"] = n;
  lj["nonzeros"] = static_cast<long>(sys.A.nonZeros());
  lj["solver"] = cfg.solver.type;
  if (!st.options.quiet)
    std::printf("level %d: %ld dofs, %ld nonzeros, assembly %.3f s\n", level, n, static_cast<long>(sys.A.nonZeros()),
                t_assembly);
  // The kernels timed for the report (every level's matvec, the finest
  // level's sweep), measurements of the run rather than part of it:
  // time_kernels in the report.
  const auto t_kernels = Clock::now();
  const double t_matvec = time_matvec(sys.A);
  const double t_sweep = level == st.output_level ? time_sweep(sys.A, sys.block_size) : 0.0;
  st.kernel_seconds += seconds_since(t_kernels);
  bool first_row = true;
  auto printer = [&](const solver::IterationRecord& r) {
    if (!st.verbose) return;
    const char* what = cfg.solver.type == "mg-cg"              ? "rel. residual"
                       : cfg.solver.type.rfind("pdas", 0) == 0 ? "KKT residual"
                                                               : "energy corr.";
    print_row(r, what, cfg.constrained(), first_row);
    first_row = false;
  };
  const solver::Vector* ref = st.references.count(level) ? &st.references[level] : nullptr;
  LevelRun run;
  if (st.data.large_deformation) {
    run = solve_large_deformation_level(st, level, sys, ref, lj);
  } else if (cfg.constrained()) {
    run = solve_contact_level(st, level, std::move(sys), ref, printer, lj);
  } else {
    run = solve_linear_level(cfg, st.hierarchy, level, sys, sys.dirichlet_values, st.last ? &*st.last : nullptr,
                             st.last_level, printer);
    if (ref) lj["reference_error"] = relative_reference_error(cfg, level, run.x, *ref, sys.A);
  }
  if (!st.options.solutions_out.empty()) {
    st.solutions[level] = run.x;
    st.solution_meshes[level] = mesh_fingerprint(mesh);
  }
  if (!st.options.quiet)
    std::printf(
        "level %d: %s %s after %d iterations (rate %.3f), setup %.3f s, solve %.3f s, matvec %.4f s, "
        "energy %.10e\n",
        level, cfg.solver.type.c_str(), run.result.converged ? "converged" : "DID NOT CONVERGE", run.result.iterations,
        run.result.rate, run.t_setup, run.t_solve, t_matvec, run.energy);
  if (run.result.converged && !run.x.allFinite()) {  // a solver that missed a NaN must not pass it off as a result
    run.result.converged = false;
    run.result.reason = "the solution has non-finite values (NaN or inf)";
  }
  if (!run.result.converged) std::fprintf(stderr, "contactmg: level %d: %s\n", level, run.result.reason.c_str());
  report_history(run.result, lj);
  report_times(t_assembly, assembly_phases, run, t_matvec, t_sweep, lj);
  lj["energy"] = run.energy;
  lj["peak_memory_bytes"] = peak_memory_bytes();
  lj["matrix_memory_bytes"] =
      static_cast<long>(run.matrix_nonzeros * (sizeof(double) + sizeof(int)) + (n + 1) * sizeof(int));
  st.last = std::move(run);
  st.last_level = level;
  return lj;
}

/// The output files and the result summary of the finest solved level.
Json finish_run(RunState& st, int level, bool converged) {
  const RunConfig& cfg = st.cfg;
  const grid::Mesh& mesh = st.hierarchy.level(level);
  const solver::Vector& x = st.last->x;
  Json result = result_summary(cfg, st.data, mesh, x, st.last->energy);
  const ConstrainedLevel* constrained = st.last_constrained ? &*st.last_constrained : nullptr;
  if (st.data.large_deformation) {
    // The output is the load-step series (written as the steps completed).
    const contact::ContactState* cs = st.last_contact ? &*st.last_contact : nullptr;
    const std::vector<Field> fields = large_deformation_fields(st.data, mesh, x, cs, result);
    if (cfg.write_output && !st.load_step_files) st.write_pair(output_stem(cfg, level), mesh, fields, converged);
    if (cs && !cs->nodes.empty()) add_contact_figures(cs->summary, x.allFinite(), result);
  } else if (cfg.write_output) {
    st.write_pair(output_stem(cfg, level), mesh, solution_fields(st.data, mesh, x, constrained, result), converged);
  }
  if (constrained) add_contact_summary(*constrained, result);
  if (cfg.hertz && constrained && constrained->solution.contact) {
    result["contact"]["hertz"] = hertz_report(*cfg.hertz, mesh, *constrained, st.options.quiet);
    const std::string stem = output_stem(cfg, level);
    if (cfg.write_output && !st.options.quiet) print_paraview_hint(st.options.output_directory, stem);
  }
  return result;
}

/// The report's file name if it belongs to the output set (--json names a
/// file in the output directory), else empty: then it is written alone.
std::string report_in_output_set(const RunConfig& cfg, const RunOptions& options) {
  if (!cfg.write_output || options.json_report.empty()) return {};
  namespace fs = std::filesystem;
  const fs::path report(options.json_report);
  const fs::path folder = report.parent_path().empty() ? fs::path(".") : report.parent_path();
  std::error_code ec1, ec2;
  const fs::path a = fs::weakly_canonical(fs::absolute(folder), ec1);
  const fs::path b = fs::weakly_canonical(fs::absolute(options.output_directory), ec2);
  if (ec1 || ec2 || a != b) return {};
  const std::string file = report.filename().string(), ext = report.extension().string();
  if ((ext == ".h5" || ext == ".xdmf") && report.stem().string().rfind(cfg.output_name, 0) == 0)
    throw InputError(fmt::format("--json '{}': the name of an output file of the run", options.json_report));
  return file;
}

/// Every output path, before any work: the folder, the report, the solution
/// file, and the visible names of the set (not directories).
void check_output_paths(const RunConfig& cfg, const RunOptions& options) {
  if (cfg.write_output && !xdmf_output_available())
    throw InputError(fmt::format(
        "{}: output.write = true, but this executable (contactmg-petsc) writes no XDMF/HDF5 output (PETSc links the "
        "MPI flavour of HDF5, which cannot share a process with the serial one): add --set output.write=false, or "
        "write the output with contactmg",
        cfg.file));
  if (cfg.write_output) {
    check_output_directory(options.output_directory, "--output");
    for (const char* ext : {".xdmf", ".h5"}) {
      const std::string f = (std::filesystem::path(options.output_directory) / (cfg.output_name + ext)).string();
      std::error_code ec;
      if (std::filesystem::is_directory(std::filesystem::symlink_status(f, ec)))
        throw InputError(fmt::format("--output '{}': '{}' is a directory", options.output_directory, f));
    }
  }
  if (!options.json_report.empty()) check_output_file(options.json_report, "--json");
  if (!options.solutions_out.empty()) check_output_file(options.solutions_out, "--solutions-out");
  if (!options.checkpoint_directory.empty() || !options.restart_directory.empty()) {
    if (!cfg.large_deformation())
      throw InputError(fmt::format(
          "{}: --checkpoint and --restart are for large-deformation runs (load steps; a [materials.NAME] model = "
          "\"svk\" or \"neo-hooke\"); this run is linear",
          cfg.file));
    if (!options.checkpoint_directory.empty()) check_output_directory(options.checkpoint_directory, "--checkpoint");
    if (!options.restart_directory.empty() && !std::filesystem::is_directory(options.restart_directory))
      throw InputError(fmt::format("--restart '{}': not a directory", options.restart_directory));
  }
  report_in_output_set(cfg, options);
}

/// The report, the output set and the solution file of a finished run.
void publish_run(RunState& st, const Json& report, int finest, bool all_converged) {
  const RunConfig& cfg = st.cfg;
  const RunOptions& options = st.options;
  // The report joins the set when it lies in the output folder; the set is
  // published by one atomic switch (apps/output_set.hh), the report alone
  // (outside the folder) and the solution file by one rename each.
  const std::string report_name = report_in_output_set(cfg, options);
  if (!report_name.empty()) {
    write_text_file((std::filesystem::path(st.output_set().folder()) / report_name).string(), report.dump());
    st.output_set().add(report_name);
  }
  if (st.output) {
    st.output->publish();
    if (!options.quiet)
      std::printf("output: %s/%s.xdmf (run %s%s)\n", options.output_directory.c_str(), output_stem(cfg, finest).c_str(),
                  st.run_id.c_str(), all_converged ? "" : ", NOT CONVERGED");
  }
  if (!options.json_report.empty() && report_name.empty()) write_text_file(options.json_report, report.dump());
  if (!options.solutions_out.empty()) write_solutions(options.solutions_out, st.solutions, st.solution_meshes);
}

}  // namespace

int run_command(const RunOptions& options, Json* report_out) {
  if (options.print_config) {
    std::fputs(config_file_text(read_run_config(options.parameter_file, options.overrides)).c_str(), stdout);
    return 0;
  }
  const auto t_start = Clock::now();
  const RunConfig cfg = read_run_config(options.parameter_file, options.overrides);
  check_solver_available(cfg);
  check_output_paths(cfg, options);
  const std::size_t memory_limit =
      options.max_memory.empty() ? default_memory_limit() : parse_memory_size(options.max_memory, "--max-memory");
  const bool scalar = cfg.problem == "laplace" || cfg.problem == "obstacle";
  grid::LoadedMesh loaded =
      load_run_mesh(cfg, [&](int dim) { return max_coarse_cells(memory_limit, dim, cfg.levels, scalar ? 1 : dim); });
  check_ambiguous_names(cfg, loaded.mesh);
  const ProblemData data = resolve_problem(cfg, loaded.mesh, body_materials(cfg, loaded.mesh));
  check_run_size(estimate_run_size(loaded.mesh, cfg.levels, data.block_size), memory_limit, cfg.file);
  const auto obstacle = make_obstacle(cfg);

  const double t_read = seconds_since(t_start);
  auto t0 = Clock::now();
  const grid::GridHierarchy hierarchy(
      std::move(loaded.mesh), cfg.levels, loaded.projector.get(),
      cfg.tet_refinement == "bey" ? grid::TetRefinement::bey : grid::TetRefinement::shortest_diagonal,
      cfg.node_ordering == "refinement" ? grid::NodeOrdering::refinement : grid::NodeOrdering::breadth_first);
  const double t_refine = seconds_since(t0);
  if (!options.quiet)
    std::printf("contactmg: %s, %dD %s, %d levels, finest %d nodes (refinement %.2f s)\n", cfg.problem.c_str(),
                hierarchy.finest().dim, grid::name(hierarchy.finest().cell_type), hierarchy.n_levels(),
                hierarchy.finest().n_nodes(), t_refine);
  const std::vector<int> solve_levels = levels_to_solve(cfg, hierarchy);
  Json report = report_header(cfg, hierarchy, solve_levels.back());
  report["time_mesh"]["read"] = t_read;  // parameters, mesh, problem data
  report["time_mesh"]["refinement"] = t_refine;
  RunState st{cfg, options, data,  hierarchy,           obstacle,      true, {},  {}, {}, -1,
              {},  {},      false, solve_levels.back(), make_run_id(), {},   0.0, {}, {}};
  report["run_id"] = st.run_id;
  st.verbose = cfg.solver.verbose && !options.quiet;
  if (!options.reference_in.empty()) {
    try {
      st.references = read_solutions(options.reference_in, &st.reference_meshes);
    } catch (const InputError& e) {
      throw InputError(fmt::format("--reference: {}", e.what()));
    }
    // Before any work: a reference of another mesh or node numbering of the
    // same size would be compared with the wrong nodes.
    for (const auto& [level, mesh] : st.reference_meshes)
      if (mesh != 0 && level < hierarchy.n_levels() && mesh != mesh_fingerprint(hierarchy.level(level)))
        throw InputError(fmt::format(
            "--reference {}: level {} was computed on another mesh or node numbering (the mesh file, size and "
            "node_ordering must be those of this run)",
            options.reference_in, level));
  }

  bool all_converged = true;
  for (int level : solve_levels) {
    report["levels"].push_back(run_level(st, level));
    all_converged = all_converged && st.last->result.converged;
    if (cfg.write_output && cfg.output_per_level && level != solve_levels.back())  // the finest: below
      st.write_pair(output_stem(cfg, level), hierarchy.level(level),
                    displacement_field(data, hierarchy.level(level), st.last->x), st.last->result.converged);
  }
  report["result"] = finish_run(st, solve_levels.back(), all_converged);
  report["converged"] = all_converged;
  report["status"] = all_converged ? "converged" : "not converged";
  report["peak_memory_bytes"] = peak_memory_bytes();
  report["time_total"] = seconds_since(t_start);
  report["time_kernels"] = st.kernel_seconds;
  publish_run(st, report, solve_levels.back(), all_converged);
  if (report_out) *report_out = std::move(report);
  return all_converged ? 0 : 1;
}

}  // namespace cmg::apps
