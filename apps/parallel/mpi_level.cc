#include "apps/parallel/mpi_level.hh"

#include <fmt/format.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "apps/constrained_solve.hh"
#include "apps/parallel/mpi_pairs.hh"
#include "apps/run_output.hh"
#include "contact/assembly.hh"
#include "parallel/distributed_monotone_multigrid.hh"
#include "parallel/distributed_multigrid.hh"
#include "parallel/distributed_pdas.hh"
#include "parallel/distributed_tnnmg.hh"
#include "parallel/distributed_vi.hh"

namespace cmg::apps::mpi {
namespace {

/// The solve's communication (all ranks) in the report, per iteration too.
void report_communication(Json& report, const parallel::CommunicationCount& mine, int iterations) {
  const parallel::CommunicationCount all = mine.total(MPI_COMM_WORLD);
  Json c = Json::object();
  c["bytes_sent"] = all.bytes_sent;
  c["messages_sent"] = all.messages_sent;
  c["reductions"] = all.reductions;
  const double per = iterations > 0 ? 1.0 / iterations : 0.0;
  c["bytes_sent_per_iteration"] = all.bytes_sent * per;
  c["messages_sent_per_iteration"] = all.messages_sent * per;
  c["reductions_per_iteration"] = all.reductions * per;
  report["communication"] = std::move(c);
}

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

/// The iteration table of the constrained solvers: per iteration a norm
/// (TNNMG, PETSc: the A-norm of the correction; PDAS: ‖F‖/s), the energy
/// and the frozen or active dofs.
void print_table(const std::vector<double>& norms, const std::vector<double>& energies,
                 const std::vector<long>& active) {
  for (std::size_t k = 0; k < norms.size(); ++k)
    fmt::print("   {:4d}   {:12.6e}   {:20.12e} {:8d}\n", k + 1, norms[k], energies[k + 1],
               k < active.size() ? active[k] : 0L);
}

/// The history of the solvers stopped on the correction: per iteration the
/// A-norm of the correction, the energy and (if given) the frozen dofs.
Json correction_history(const std::vector<double>& corrections, const std::vector<double>& energies,
                        const std::vector<long>& frozen) {
  Json history = Json::array();
  for (std::size_t k = 0; k < corrections.size(); ++k) {
    Json row = Json::object();
    row["iteration"] = static_cast<long>(k + 1);
    row["correction"] = corrections[k];
    row["energy"] = energies[k + 1];
    if (k < frozen.size()) row["frozen"] = frozen[k];
    history.push_back(std::move(row));
  }
  return history;
}

SolverOutcome run_linear(const std::string& type, const RunConfig& cfg, const parallel::DistributedGridHierarchy& h,
                         const LevelProblem& p, Vec x, Json& report) {
  parallel::DistributedMultigridOptions mo;
  mo.cg = type == "mg-cg";
  mo.smoothing = cfg.solver.pre_smoothing;
  mo.cycle_gamma = cfg.solver.cycle == "W" ? 2 : 1;
  mo.tolerance = cfg.solver.tolerance;
  mo.max_iterations = cfg.solver.max_iterations;
  SolverOutcome out;
  double t = MPI_Wtime();
  const parallel::DistributedMultigridSolver mg(h, p.sys, mo, p.level);
  out.rank_setup_seconds = MPI_Wtime() - t;
  out.setup_seconds = max_over_ranks(out.rank_setup_seconds);
  const parallel::DistributedSolveResult r = mg.solve(x);
  out.rank_solve_seconds = r.solve_seconds;
  out.solve_seconds = max_over_ranks(out.rank_solve_seconds);
  out.converged = r.converged;
  out.iterations = r.iterations;
  Json history = Json::array();
  for (double v : r.residual_norms) history.push_back(v);
  report["residual_history"] = std::move(history);
  report["stop_reason"] = r.reason;
  out.rank_communication = r.communication;
  report_communication(report, r.communication, r.iterations);
  return out;
}

SolverOutcome run_tnnmg(const RunConfig& cfg, const parallel::DistributedGridHierarchy& h, const LevelProblem& p, Vec x,
                        bool quiet, Json& report) {
  parallel::DistributedTnnmgOptions to;
  to.pre_smoothing = cfg.solver.nonlinear_pre_smoothing;
  to.post_smoothing = cfg.solver.nonlinear_post_smoothing;
  to.pcg = cfg.solver.linear_correction == "pcg";
  to.linear_cycles = cfg.solver.linear_steps;
  to.cycle_smoothing = cfg.solver.pre_smoothing;
  to.cycle_gamma = cfg.solver.cycle == "W" ? 2 : 1;
  to.tolerance = cfg.solver.tolerance;
  to.max_iterations = cfg.solver.max_iterations;
  to.relative_to_iterate = true;  // contactmg run's criterion (contact::ContactSolveOptions)
  to.discretization_stop = cfg.solver.discretization_stop && p.nested_start;
  to.discretization_fraction = cfg.solver.discretization_fraction;
  SolverOutcome out;
  double t = MPI_Wtime();
  parallel::DistributedTnnmg tnnmg(h, p.sys, p.lower, p.upper, to, p.level);
  out.rank_setup_seconds = MPI_Wtime() - t;
  out.setup_seconds = max_over_ranks(out.rank_setup_seconds);
  t = MPI_Wtime();
  const parallel::DistributedTnnmgResult r = tnnmg.solve(x);  // projects the start onto the box first
  out.rank_solve_seconds = MPI_Wtime() - t;
  out.solve_seconds = max_over_ranks(out.rank_solve_seconds);
  out.converged = r.converged;
  out.iterations = r.iterations;
  report["history"] = correction_history(r.corrections, r.energies, r.active);
  report["energy_increases"] = r.energy_increases;
  report["truncation_updates"] = r.truncation_updates;
  report["stop_reason"] = r.reason;
  out.rank_communication = r.communication;
  report_communication(report, r.communication, r.iterations);
  report["active_dofs"] = r.active.empty() ? 0L : r.active.back();
  report["tnnmg_phases"] = Json::object();
  report["tnnmg_phases"]["smoothing"] = max_over_ranks(r.smoothing_seconds);
  report["tnnmg_phases"]["truncation"] = max_over_ranks(r.truncation_seconds);
  report["tnnmg_phases"]["linear"] = max_over_ranks(r.linear_seconds);
  report["tnnmg_phases"]["line_search"] = max_over_ranks(r.line_search_seconds);
  if (h.rank() == 0 && !quiet) print_table(r.corrections, r.energies, r.active);
  return out;
}

SolverOutcome run_mmg(const RunConfig& cfg, const parallel::DistributedGridHierarchy& h, const LevelProblem& p, Vec x,
                      bool quiet, Json& report) {
  parallel::DistributedMonotoneMultigridOptions mo;
  mo.pre_smoothing = cfg.solver.pre_smoothing;
  mo.post_smoothing = cfg.solver.post_smoothing;
  mo.tolerance = cfg.solver.tolerance;
  mo.max_iterations = cfg.solver.max_iterations;
  mo.relative_to_iterate = true;  // contactmg run's criterion
  mo.discretization_stop = cfg.solver.discretization_stop && p.nested_start;
  mo.discretization_fraction = cfg.solver.discretization_fraction;
  SolverOutcome out;
  double t = MPI_Wtime();
  parallel::DistributedMonotoneMultigrid mmg(h, p.sys, p.lower, p.upper, mo, p.level);
  out.rank_setup_seconds = MPI_Wtime() - t;
  out.setup_seconds = max_over_ranks(out.rank_setup_seconds);
  t = MPI_Wtime();
  const parallel::DistributedMonotoneMultigridResult r = mmg.solve(x);
  out.rank_solve_seconds = MPI_Wtime() - t;
  out.solve_seconds = max_over_ranks(out.rank_solve_seconds);
  out.converged = r.converged;
  out.iterations = r.iterations;
  report["history"] = correction_history(r.corrections, r.energies, r.active);
  report["energy_increases"] = r.energy_increases;
  report["truncation_updates"] = r.truncation_updates;
  report["stop_reason"] = r.reason;
  report["coarse_cutbacks"] = r.cutbacks;
  Json monotone = Json::array();
  for (char m : r.monotone_levels) monotone.push_back(m ? "monotone" : "conservative");
  report["obstacle_restriction"] = std::move(monotone);
  out.rank_communication = r.communication;
  report_communication(report, r.communication, r.iterations);
  report["active_dofs"] = r.active.empty() ? 0L : r.active.back();
  report["mmg_phases"] = Json::object();
  report["mmg_phases"]["smoothing"] = max_over_ranks(r.smoothing_seconds);
  report["mmg_phases"]["truncation"] = max_over_ranks(r.truncation_seconds);
  report["mmg_phases"]["coarsest"] = max_over_ranks(r.coarse_seconds);
  if (h.rank() == 0 && !quiet) print_table(r.corrections, r.energies, r.active);
  return out;
}

SolverOutcome run_pdas(const std::string& type, const RunConfig& cfg, const parallel::DistributedGridHierarchy& h,
                       const LevelProblem& p, Vec x, bool quiet, Json& report) {
  parallel::DistributedPdasOptions po;
  po.inner = type == "pdas-mg" ? parallel::DistributedPdasOptions::Inner::multigrid
                               : parallel::DistributedPdasOptions::Inner::direct;
  po.c = cfg.solver.pdas_c;
  po.tolerance = cfg.solver.tolerance;
  po.max_steps = cfg.solver.max_iterations;
  po.cycle_smoothing = cfg.solver.pre_smoothing;
  po.cycle_gamma = cfg.solver.cycle == "W" ? 2 : 1;
  SolverOutcome out;
  double t = MPI_Wtime();
  parallel::DistributedPrimalDualActiveSet pdas(h, p.sys, p.lower, p.upper, po, p.level);
  out.rank_setup_seconds = MPI_Wtime() - t;
  out.setup_seconds = max_over_ranks(out.rank_setup_seconds);
  const parallel::DistributedPdasResult r = pdas.solve(x);
  out.rank_solve_seconds = r.solve_seconds;
  out.solve_seconds = max_over_ranks(out.rank_solve_seconds);
  out.converged = r.converged;
  out.iterations = r.iterations;
  Json history = Json::array();
  long inner = 0;
  for (int k = 1; k <= r.iterations; ++k) {
    Json row = Json::object();
    row["iteration"] = static_cast<long>(k);
    row["kkt"] = r.kkt[k];
    row["energy"] = r.energies[k];
    row["active"] = r.active[k - 1];
    row["active_changes"] = r.changes[k - 1];
    row["inner_iterations"] = r.inner_iterations[k - 1];
    inner += std::max(0, r.inner_iterations[k - 1]);
    history.push_back(std::move(row));
  }
  report["history"] = std::move(history);
  report["inner"] = pdas.name() == "pdas-direct" ? "MUMPS Cholesky" : "CG + V-cycle";
  report["linear_iterations"] = inner;
  report["inner_not_converged"] = r.inner_not_converged;
  report["stop_reason"] = r.reason;
  out.rank_communication = r.communication;
  report_communication(report, r.communication, r.iterations);
  report["active_dofs"] = r.active.empty() ? 0L : r.active.back();
  report["pdas_phases"] = Json::object();
  report["pdas_phases"]["truncation"] = max_over_ranks(r.truncation_seconds);
  report["pdas_phases"]["inner_solve"] = max_over_ranks(r.inner_seconds);
  if (h.rank() == 0 && !quiet) print_table(std::vector<double>(r.kkt.begin() + 1, r.kkt.end()), r.energies, r.active);
  if (h.rank() == 0 && !r.converged) fmt::print("contactmg-mpi: {}: {}\n", type, r.reason);
  return out;
}

SolverOutcome run_vi(const std::string& type, const RunConfig& cfg, const parallel::DistributedGridHierarchy& h,
                     const LevelProblem& p, Vec x, bool quiet, Json& report) {
  parallel::DistributedViOptions vo;
  vo.method =
      type == "petsc-ssls" ? parallel::VariationalInequalityMethod::ssls : parallel::VariationalInequalityMethod::rsls;
  vo.tolerance = cfg.solver.tolerance;
  vo.max_iterations = cfg.solver.max_iterations;
  vo.hierarchy = &h;  // rsls: PCMG on the hierarchy (ssls: BoomerAMG)
  vo.level = p.level;
  vo.smoothing = cfg.solver.pre_smoothing;
  vo.cycle_gamma = cfg.solver.cycle == "W" ? 2 : 1;
  SolverOutcome out;
  const double t = MPI_Wtime();
  const parallel::DistributedViResult v = parallel::solve_variational_inequality(p.sys, p.lower, p.upper, x, vo);
  out.rank_solve_seconds = MPI_Wtime() - t;
  out.solve_seconds = max_over_ranks(out.rank_solve_seconds);
  out.converged = v.converged;
  out.iterations = v.iterations;
  report["history"] = correction_history(v.corrections, v.energies, {});
  report["linear_iterations"] = v.linear_iterations;
  report["stop_reason"] = v.reason;
  out.rank_communication = v.communication;
  report_communication(report, v.communication, v.iterations);
  report["preconditioner"] = type == "petsc-rsls" ? "PCMG on ContactMG's prolongations" : "BoomerAMG";
  if (h.rank() == 0 && !quiet) print_table(v.corrections, v.energies, {});
  return out;
}

/// The contact sets of the level (the obstacle's, the contact pairs'; glued
/// pairs left out, as ContactProblem::summarize) summarised on the rank's
/// owned contact nodes, merged; `nodes` the local nodes in that order. The
/// residual r̃ = b̃ − Ãx̃ in the frames, active within round-off of the
/// geometry's size. Collective; nothing without contact sets.
struct LevelContact {
  std::vector<int> nodes;
  contact::ContactSummary summary;
};
LevelContact summarize_level_contact(const parallel::DistributedGridHierarchy& h, const LevelProblem& p, Vec x) {
  std::vector<const contact::SignoriniContact*> sets;
  if (p.signorini) sets.push_back(&*p.signorini);
  for (const contact::SignoriniContact& pc : p.pairs)
    if (!pc.glued()) sets.push_back(&pc);
  LevelContact out;
  if (sets.empty()) return out;
  const parallel::DistributedLevel& level = h.level(p.level);
  const int d = p.sys.block_size;
  parallel::Handle<Vec> res;
  CMG_PETSC_CALL(VecDuplicate(x, res.out()));
  CMG_PETSC_CALL(MatMult(p.sys.A, x, res));
  CMG_PETSC_CALL(VecAYPX(res, -1.0, p.sys.b));
  const double extent = global_extent(level.mesh);
  const solver::Vector xl = parallel::local_values(level, d, x), rl = parallel::local_values(level, d, res);
  contact::ContactSummary& all = out.summary;
  for (const contact::SignoriniContact* set : sets) {
    const contact::ContactSummary s =
        contact::summarize_contact(*set, level.mesh, xl, rl, 1e-12 * std::max(extent, 1.0));
    for (const contact::ContactNode& c : set->nodes()) out.nodes.push_back(c.node);
    all.pressure.insert(all.pressure.end(), s.pressure.begin(), s.pressure.end());
    all.gap.insert(all.gap.end(), s.gap.begin(), s.gap.end());
    all.active.insert(all.active.end(), s.active.begin(), s.active.end());
    all.n_contact_nodes += s.n_contact_nodes;
    all.n_active += s.n_active;
    for (int k = 0; k < 3; ++k) all.total_force[k] += s.total_force[k];
  }
  return out;
}

}  // namespace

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

double global_extent(const grid::Mesh& mesh) {
  double lo[3], hi[3], glo[3], ghi[3];
  for (int k = 0; k < 3; ++k) lo[k] = std::numeric_limits<double>::infinity(), hi[k] = -lo[k];
  for (const grid::Point& q : mesh.nodes)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
  MPI_Allreduce(lo, glo, 3, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(hi, ghi, 3, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return std::hypot(ghi[0] - glo[0], ghi[1] - glo[1], ghi[2] - glo[2]);
}

double max_over_ranks(double t) {
  double out = t;
  MPI_Allreduce(&t, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

std::vector<std::string> parallel_solvers(const RunConfig& c) {
  if (!c.constrained()) return {"mg", "mg-cg"};
  return {"tnnmg", "mmg", "pdas-mg", "pdas-cholmod", "petsc-rsls", "petsc-ssls"};
}

LevelProblem assemble_level(const RunConfig& cfg, const ProblemData& data, const parallel::DistributedGridHierarchy& h,
                            int level) {
  const parallel::DistributedLevel& fine = h.level(level);
  const double t = MPI_Wtime();
  const int d = data.block_size;
  const long owned = static_cast<long>(fine.n_owned_nodes) * d;
  contact::LinearSystem local =
      data.elastic
          ? contact::assemble_elasticity(fine.mesh, data.elastic_materials, data.body_force, data.conditions, nullptr,
                                         owned)
          : contact::assemble_laplace(fine.mesh, data.conductivity, data.source, data.conditions, nullptr, owned);
  LevelProblem p;
  p.level = level;
  // Signorini: the rotated frames and bounds of the rank's contact nodes
  // (contact/signorini.hh on the local mesh: exact for the owned rows and
  // their columns, whose boundary facets the ghost layers hold).
  solver::Vector local_lower, local_upper;
  if (cfg.problem == "signorini" && cfg.has_obstacle()) {
    p.obstacle = make_obstacle(cfg);
    const contact::Obstacle& rigid = *p.obstacle;
    contact::SignoriniOptions so;
    so.search_distance = cfg.contact.search_distance;
    so.allow_initial_penetration = cfg.obstacle.allow_initial_penetration;
    std::string bad;
    try {
      p.signorini.emplace(fine.mesh, cfg.contact.boundaries, rigid, local.fixed, d, so);
    } catch (const std::runtime_error& e) {  // data errors (penetration, Dirichlet/rotation): this rank's nodes
      bad = fmt::format("{}: {}", cfg.file, e.what());
    }
    agree_on_input_error(bad);
    p.signorini->bounds(local.fixed, local.dirichlet_values, local_lower, local_upper);
    p.signorini->rotate_system(local.A, local.b);
  }
  p.sys = parallel::distribute(h, level, local);
  if (p.signorini && p.signorini->n_rotated() > 0) p.sys.frames = owned_frames(*p.signorini, fine.n_owned_nodes);
  if (!cfg.contact.pairs.empty()) add_mortar_pairs(cfg, h, level, local, p, local_lower, local_upper);
  contact::LinearSystem().swap(local);

  if (cfg.constrained()) {
    p.lower.resize(owned);
    p.upper.resize(owned);
    const std::optional<contact::Expression> lo =
        cfg.obstacle.lower ? std::optional(to_expression(*cfg.obstacle.lower)) : std::nullopt;
    const std::optional<contact::Expression> hi =
        cfg.obstacle.upper ? std::optional(to_expression(*cfg.obstacle.upper)) : std::nullopt;
    if (cfg.problem == "obstacle" && !lo && !hi)
      throw InputError(cfg.file + ": an obstacle problem needs obstacle.lower or obstacle.upper");
    const PetscScalar* ba = nullptr;
    CMG_PETSC_CALL(VecGetArrayRead(p.sys.b, &ba));  // b at fixed dofs = their values
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::string bad;
    for (long i = 0; i < owned && bad.empty(); ++i) {
      const grid::Point& x = fine.mesh.nodes[i / d];
      if (p.signorini || !p.pairs.empty()) {
        p.lower[i] = local_lower[i];
        p.upper[i] = local_upper[i];
      } else {
        p.lower[i] = p.sys.fixed[i] ? ba[i] : (lo ? (*lo)(x[0], x[1], x[2]) : -inf);
        p.upper[i] = p.sys.fixed[i] ? ba[i] : (hi ? (*hi)(x[0], x[1], x[2]) : inf);
      }
      if (!(p.lower[i] <= p.upper[i]))  // NaN too
        bad = fmt::format("{}: obstacle.lower = {} is not ≤ obstacle.upper = {} at ({}, {}, {}){}", cfg.file,
                          p.lower[i], p.upper[i], x[0], x[1], x[2],
                          p.sys.fixed[i] ? " (a Dirichlet node: its value must lie between them)" : "");
    }
    CMG_PETSC_CALL(VecRestoreArrayRead(p.sys.b, &ba));
    agree_on_input_error(bad);
    // A dof held by its bounds (lower = upper: glued slave dofs) is fixed
    // for the solvers, as solver::BoxConstrainedProblem makes it serially.
    for (long i = 0; i < owned; ++i) p.sys.fixed[i] = p.sys.fixed[i] || p.lower[i] == p.upper[i];
  }
  p.rank_assembly_seconds = MPI_Wtime() - t;
  p.assembly_seconds = max_over_ranks(p.rank_assembly_seconds);
  return p;
}

parallel::Handle<Vec> start_vector(const parallel::DistributedGridHierarchy& h, const LevelProblem& p,
                                   Vec coarse_solution) {
  const int d = p.sys.block_size;
  parallel::Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(p.sys.b, x.out()));
  if (coarse_solution) {
    const parallel::Handle<Mat> P = parallel::distributed_prolongation(h, p.level, d);
    if (p.sys.change_inverse.get()) {
      parallel::Handle<Vec> u;
      CMG_PETSC_CALL(VecDuplicate(x, u.out()));
      CMG_PETSC_CALL(MatMult(P, coarse_solution, u));
      CMG_PETSC_CALL(MatMultAdd(p.sys.change_inverse, u, u, x));  // x̃ = u + (T⁻¹ − I) u
    } else {
      CMG_PETSC_CALL(MatMult(P, coarse_solution, x));
      rotate(x, p.sys.frames, d, false);
    }
  } else {
    CMG_PETSC_CALL(VecSet(x, 0.0));
  }
  PetscScalar* xa = nullptr;
  const PetscScalar* ba = nullptr;
  CMG_PETSC_CALL(VecGetArray(x, &xa));
  CMG_PETSC_CALL(VecGetArrayRead(p.sys.b, &ba));
  // Fixed dofs at their values: b's entries, unless a basis change mixed
  // them into b̃ (then the bounds hold them, lower = upper).
  for (std::size_t i = 0; i < p.sys.fixed.size(); ++i)
    if (p.sys.fixed[i]) xa[i] = p.lower.empty() ? ba[i] : p.lower[i];
  CMG_PETSC_CALL(VecRestoreArrayRead(p.sys.b, &ba));
  CMG_PETSC_CALL(VecRestoreArray(x, &xa));
  return x;
}

SolverOutcome run_solver(const std::string& type, const RunConfig& cfg, const parallel::DistributedGridHierarchy& h,
                         const LevelProblem& p, Vec x, bool quiet, Json& report) {
  if (type == "mg" || type == "mg-cg") return run_linear(type, cfg, h, p, x, report);
  if (type == "tnnmg") return run_tnnmg(cfg, h, p, x, quiet, report);
  if (type == "mmg") return run_mmg(cfg, h, p, x, quiet, report);
  if (type == "pdas-mg" || type == "pdas-cholmod") return run_pdas(type, cfg, h, p, x, quiet, report);
  if (type == "petsc-rsls" || type == "petsc-ssls") return run_vi(type, cfg, h, p, x, quiet, report);
  throw InputError(fmt::format("{}: solver '{}' is not available in contactmg-mpi", cfg.file, type));
}

double physical_energy(const LevelProblem& p, Vec x) {
  // ½uᵀKu − fᵀu = ½xᵀAx − bᵀx + the Dirichlet offset (each rank's share
  // from its owned rows; Tᵀ A T leaves it unchanged).
  parallel::Handle<Vec> Ax;
  CMG_PETSC_CALL(VecDuplicate(x, Ax.out()));
  CMG_PETSC_CALL(MatMult(p.sys.A, x, Ax));
  PetscScalar xAx = 0, bx = 0;
  CMG_PETSC_CALL(VecDot(x, Ax, &xAx));
  CMG_PETSC_CALL(VecDot(p.sys.b, x, &bx));
  double offset = 0.0;
  MPI_Allreduce(&p.sys.energy_offset, &offset, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return 0.5 * xAx - bx + offset;
}

void report_contact(const parallel::DistributedGridHierarchy& h, const LevelProblem& p, Vec x, Json& report) {
  bool contact_pairs = false;
  for (const contact::SignoriniContact& pc : p.pairs) contact_pairs = contact_pairs || !pc.glued();
  if (!p.signorini && contact_pairs) {
    // Mortar pairs: the force on the slave bodies and the active slave
    // nodes, as ContactProblem::summarize gives them (glued pairs left out).
    const LevelContact c = summarize_level_contact(h, p, x);
    double total[3] = {0, 0, 0};
    long active = c.summary.n_active, all_active = 0;
    MPI_Allreduce(c.summary.total_force.data(), total, 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    MPI_Allreduce(&active, &all_active, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    Json f = Json::array();
    for (double v : total) f.push_back(v);
    report["contact_force"] = std::move(f);
    report["active_nodes"] = all_active;
    return;
  }
  if (!p.signorini) return;
  // The force on the body, Σ −Q r̃ over the owned contact nodes' free dofs
  // (r̃ = b̃ − Ãx̃, contact/signorini.hh), summed over the ranks.
  const int d = p.sys.block_size;
  const int n_owned = h.level(p.level).n_owned_nodes;
  parallel::Handle<Vec> res;
  CMG_PETSC_CALL(VecDuplicate(x, res.out()));
  CMG_PETSC_CALL(MatMult(p.sys.A, x, res));
  CMG_PETSC_CALL(VecAYPX(res, -1.0, p.sys.b));
  const PetscScalar *ra = nullptr, *xr = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(res, &ra));
  CMG_PETSC_CALL(VecGetArrayRead(x, &xr));
  double force[3] = {0, 0, 0}, total[3] = {0, 0, 0};
  long touching = 0, all_touching = 0;
  for (const contact::ContactNode& c : p.signorini->nodes()) {
    if (c.node >= n_owned) continue;
    double rl[3] = {0, 0, 0};
    for (int k = 0; k < d; ++k)
      if (!p.sys.fixed[static_cast<std::size_t>(c.node) * d + k]) rl[k] = ra[c.node * d + k];
    for (int a = 0; a < d; ++a)
      force[a] -= c.rotated ? c.frame[3 * a] * rl[0] + c.frame[3 * a + 1] * rl[1] + c.frame[3 * a + 2] * rl[2] : rl[a];
    const long i = static_cast<long>(c.node) * d + (c.rotated ? 0 : c.component);
    touching += !p.sys.fixed[i] && (xr[i] == p.lower[i] || xr[i] == p.upper[i]);
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(x, &xr));
  CMG_PETSC_CALL(VecRestoreArrayRead(res, &ra));
  MPI_Allreduce(force, total, 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  MPI_Allreduce(&touching, &all_touching, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  Json f = Json::array();
  for (double v : total) f.push_back(v);
  report["contact_force"] = std::move(f);
  report["active_nodes"] = all_touching;
}

void to_global(const LevelProblem& p, Vec x) {
  if (!p.sys.change.get()) {
    rotate(x, p.sys.frames, p.sys.block_size, true);
    return;
  }
  parallel::Handle<Vec> u;
  CMG_PETSC_CALL(VecDuplicate(x, u.out()));
  CMG_PETSC_CALL(MatMultAdd(p.sys.change, x, x, u));  // u = x̃ + (T − I) x̃
  CMG_PETSC_CALL(VecCopy(u, x));
}

std::vector<Field> output_fields(const ProblemData& data, const parallel::DistributedGridHierarchy& h,
                                 const LevelProblem& p, Vec x) {
  const parallel::DistributedLevel& level = h.level(p.level);
  const grid::Mesh& mesh = level.mesh;
  const int d = p.sys.block_size;
  parallel::Handle<Vec> u;
  CMG_PETSC_CALL(VecDuplicate(x, u.out()));
  CMG_PETSC_CALL(VecCopy(x, u));
  to_global(p, u);
  Json ignored = Json::object();
  std::vector<Field> fields = solution_fields(data, mesh, parallel::local_values(level, d, u), nullptr, ignored);
  bool contact_sets = p.signorini.has_value();
  for (const contact::SignoriniContact& pc : p.pairs) contact_sets = contact_sets || !pc.glued();
  if (contact_sets) {
    const LevelContact c = summarize_level_contact(h, p, x);
    add_contact_fields(mesh, c.nodes, c.summary, fields);
  } else if (!p.lower.empty()) {
    // The obstacle problem: a node is active where its value sits on a bound.
    Field act{Field::Center::node, "active", 1, std::vector<double>(mesh.n_nodes(), 0.0)};
    const PetscScalar* xa = nullptr;
    CMG_PETSC_CALL(VecGetArrayRead(x, &xa));
    for (std::size_t i = 0; i < p.lower.size(); ++i)
      if (!p.sys.fixed[i] && (xa[i] == p.lower[i] || xa[i] == p.upper[i])) act.values[i / d] = 1.0;
    CMG_PETSC_CALL(VecRestoreArrayRead(x, &xa));
    fields.push_back(std::move(act));
  }
  return fields;
}

}  // namespace cmg::apps::mpi
