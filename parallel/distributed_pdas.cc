#include "parallel/distributed_pdas.hh"

#include <fmt/format.h>
#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "solver/primal_dual_active_set.hh"

namespace cmg::parallel {
namespace {

// splitmix64's finaliser, as the serial solver's: spreads (dof, side) over
// 64 bits, so that the sum over the ranks identifies an active set.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double global_sum(double v, MPI_Comm comm) {
  double out = 0.0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_SUM, comm);
  return out;
}

std::string sci(double v) { return fmt::format("{:.3e}", v); }

}  // namespace

const char* name(DistributedPdasOptions::Inner inner) {
  return inner == DistributedPdasOptions::Inner::direct ? "pdas-direct" : "pdas-mg";
}

// The state of one solve() that its steps share.
struct DistributedPrimalDualActiveSet::State {
  Handle<Vec> lambda, delta;  // b − A x of the current iterate; the step
  double s = 0.0, f = 0.0, f0 = 0.0, f_prev = 0.0, eta_prev = 0.0;
  std::unordered_map<std::uint64_t, std::pair<int, int>> seen;  // set hash → (first step, revisits)
  std::vector<signed char> next;                                // the predicted sides
  long changes = 0, lower = 0, upper = 0;                       // of `next`, over all ranks
  std::uint64_t hash = 0;                                       // of `next`
};

DistributedPrimalDualActiveSet::DistributedPrimalDualActiveSet(const DistributedGridHierarchy& h,
                                                               const DistributedLinearSystem& system,
                                                               std::vector<double> lower, std::vector<double> upper,
                                                               DistributedPdasOptions options, int level)
    : h_(h), system_(system), lower_(std::move(lower)), upper_(std::move(upper)), options_(options) {
  const double t0 = MPI_Wtime();
  const std::size_t n = system.fixed.size();
  if (lower_.size() != n || upper_.size() != n)
    throw std::invalid_argument("DistributedPrimalDualActiveSet: bounds are not one per owned dof");
  if (!(options_.c > 0.0)) throw std::invalid_argument("DistributedPrimalDualActiveSet: c must be > 0");
  Handle<Vec> d;
  CMG_PETSC_CALL(VecDuplicate(system.b, d.out()));
  CMG_PETSC_CALL(MatGetDiagonal(system.A, d));
  diag_ = owned_values(d);
  double sum = 0.0, count = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (system.fixed[i]) continue;
    if (!(diag_[i] > 0.0))
      throw std::invalid_argument(
          fmt::format("DistributedPrimalDualActiveSet: the diagonal of free dof {} is {}", i, diag_[i]));
    sum += diag_[i];
    count += 1.0;
  }
  sum = global_sum(sum, h.comm());
  count = global_sum(count, h.comm());
  if (count > 0.0) mean_diagonal_ = sum / count;
  side_.assign(n, 0);

  truncated_.block_size = system.block_size;
  truncated_.fixed = system.fixed;
  truncated_.frames = system.frames;
  truncated_.prolongations = system.prolongations;
  CMG_PETSC_CALL(MatDuplicate(system.A, MAT_COPY_VALUES, truncated_.A.out()));
  CMG_PETSC_CALL(VecDuplicate(system.b, truncated_.b.out()));
  if (options_.inner == DistributedPdasOptions::Inner::multigrid) {
    DistributedMultigridOptions mo;
    mo.cg = true;
    mo.smoothing = options_.cycle_smoothing;
    mo.cycle_gamma = options_.cycle_gamma;
    mo.max_iterations = options_.max_inner_iterations;
    cycle_ = std::make_unique<DistributedMultigridSolver>(h, truncated_, mo, level);
  } else {
    CMG_PETSC_CALL(KSPCreate(h.comm(), direct_.out()));
    CMG_PETSC_CALL(KSPSetOptionsPrefix(direct_, "contactmg_pdas_"));
    CMG_PETSC_CALL(KSPSetOperators(direct_, truncated_.A, truncated_.A));
    CMG_PETSC_CALL(KSPSetType(direct_, KSPPREONLY));
    PC pc;
    CMG_PETSC_CALL(KSPGetPC(direct_, &pc));
    // Â is symmetric positive definite (A's free block, a positive diagonal
    // elsewhere): Cholesky, half of LU's factor.
    CMG_PETSC_CALL(MatSetOption(truncated_.A, MAT_SYMMETRIC, PETSC_TRUE));
    CMG_PETSC_CALL(MatSetOption(truncated_.A, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
    CMG_PETSC_CALL(MatSetOption(truncated_.A, MAT_SPD, PETSC_TRUE));
    CMG_PETSC_CALL(PCSetType(pc, PCCHOLESKY));
    CMG_PETSC_CALL(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
    CMG_PETSC_CALL(KSPSetErrorIfNotConverged(direct_, PETSC_FALSE));
    CMG_PETSC_CALL(KSPSetFromOptions(direct_));
    CMG_PETSC_CALL(KSPSetUp(direct_));  // the analysis (and a first factorisation) of A's pattern
  }
  setup_seconds_ = MPI_Wtime() - t0;
}

DistributedPrimalDualActiveSet::~DistributedPrimalDualActiveSet() = default;

void DistributedPrimalDualActiveSet::predict(Vec x, Vec lambda, bool newton_multiplier, State& st) const {
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(VecGetOwnershipRange(x, &first, &end));
  const PetscScalar *xa = nullptr, *la = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(x, &xa));
  CMG_PETSC_CALL(VecGetArrayRead(lambda, &la));
  const std::size_t n = lower_.size();
  st.next.assign(n, 0);
  long counts[3] = {0, 0, 0};
  std::uint64_t hash = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!system_.fixed[i]) {
      // As the serial solver: the Newton multiplier vanishes on the last
      // inactive set (b − A x there is the inner solve's error).
      const double li = newton_multiplier && side_[i] == 0 ? 0.0 : la[i];
      const double ci = options_.c * diag_[i];
      if (li + ci * (xa[i] - lower_[i]) < 0.0)
        st.next[i] = -1;
      else if (li + ci * (xa[i] - upper_[i]) > 0.0)
        st.next[i] = 1;
    }
    counts[0] += st.next[i] != side_[i];
    counts[1] += st.next[i] < 0;
    counts[2] += st.next[i] > 0;
    if (st.next[i] != 0) hash += mix(2 * static_cast<std::uint64_t>(first + i) + (st.next[i] > 0));
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(lambda, &la));
  CMG_PETSC_CALL(VecRestoreArrayRead(x, &xa));
  long totals[3] = {0, 0, 0};
  MPI_Allreduce(counts, totals, 3, MPI_LONG, MPI_SUM, h_.comm());
  MPI_Allreduce(&hash, &st.hash, 1, MPI_UINT64_T, MPI_SUM, h_.comm());  // wraps modulo 2⁶⁴: still a sum
  st.changes = totals[0];
  st.lower = totals[1];
  st.upper = totals[2];
}

double DistributedPrimalDualActiveSet::kkt_norm(Vec x, Vec lambda) const {
  const PetscScalar *xa = nullptr, *la = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(x, &xa));
  CMG_PETSC_CALL(VecGetArrayRead(lambda, &la));
  double sum = 0.0;
  for (std::size_t i = 0; i < lower_.size(); ++i) {
    if (system_.fixed[i]) continue;
    const double ci = options_.c * diag_[i];
    const double f =
        la[i] - std::max(0.0, la[i] + ci * (xa[i] - upper_[i])) - std::min(0.0, la[i] + ci * (xa[i] - lower_[i]));
    sum += f * f;
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(lambda, &la));
  CMG_PETSC_CALL(VecRestoreArrayRead(x, &xa));
  return std::sqrt(global_sum(sum, h_.comm()));
}

// The step on side_: x_A to its bounds, Â δ = (b − A x) cut to the free
// set, x += δ. False on an inner failure (res.reason set).
bool DistributedPrimalDualActiveSet::solve_step(Vec x, double target, State& st, DistributedPdasResult& res) {
  double t0 = MPI_Wtime();
  const std::size_t n = lower_.size();
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(VecGetOwnershipRange(x, &first, &end));
  std::vector<PetscInt> cut;
  PetscScalar* xa = nullptr;
  CMG_PETSC_CALL(VecGetArray(x, &xa));
  for (std::size_t i = 0; i < n; ++i) {
    truncated_.fixed[i] = system_.fixed[i] || side_[i] != 0;
    if (side_[i] != 0) xa[i] = side_[i] < 0 ? lower_[i] : upper_[i];
    if (truncated_.fixed[i]) cut.push_back(first + static_cast<PetscInt>(i));
  }
  CMG_PETSC_CALL(VecRestoreArray(x, &xa));
  CMG_PETSC_CALL(MatCopy(system_.A, truncated_.A, SAME_NONZERO_PATTERN));
  // A diagonal of A's scale at the cut dofs, so that the pivots (MUMPS's
  // relative threshold, the coarse LU) see a matrix of one scale.
  CMG_PETSC_CALL(MatZeroRowsColumns(truncated_.A, static_cast<PetscInt>(cut.size()), cut.data(), mean_diagonal_,
                                    nullptr, nullptr));
  if (cycle_) cycle_->update(truncated_.fixed);
  res.truncation_seconds += MPI_Wtime() - t0;

  t0 = MPI_Wtime();
  CMG_PETSC_CALL(MatMult(system_.A, x, truncated_.b));
  CMG_PETSC_CALL(VecAYPX(truncated_.b, -1.0, system_.b));
  PetscScalar* ra = nullptr;
  CMG_PETSC_CALL(VecGetArray(truncated_.b, &ra));
  for (std::size_t i = 0; i < n; ++i)
    if (truncated_.fixed[i]) ra[i] = 0.0;
  CMG_PETSC_CALL(VecRestoreArray(truncated_.b, &ra));
  PetscReal r0 = 0.0;
  CMG_PETSC_CALL(VecNorm(truncated_.b, NORM_2, &r0));
  CMG_PETSC_CALL(VecSet(st.delta, 0.0));
  int inner = -1;
  bool ok = true;
  std::string why;
  if (cycle_) {
    inner = 0;
    if (r0 > target) {
      // ‖r_I‖ ≤ η_k ‖F_{k−1}‖, the inexact Newton condition (r_I = λ_I of the new iterate).
      cycle_->set_stop_criterion(target / r0, options_.max_inner_iterations);
      const DistributedSolveResult r = cycle_->solve(st.delta);
      inner = r.iterations;
      if (!r.converged) {
        const bool hit_limit = r.iterations >= options_.max_inner_iterations && !r.residual_norms.empty() &&
                               std::isfinite(r.residual_norms.back());
        if (hit_limit)
          ++res.inner_not_converged;
        else
          ok = false, why = "inner CG failed: " + r.reason;
      }
    }
  } else {
    CMG_PETSC_CALL(KSPSolve(direct_, truncated_.b, st.delta));
    KSPConvergedReason reason;
    CMG_PETSC_CALL(KSPGetConvergedReason(direct_, &reason));
    if (reason < 0) ok = false, why = std::string("MUMPS on the reduced system: ") + KSPConvergedReasons[reason];
  }
  res.inner_seconds += MPI_Wtime() - t0;
  res.inner_iterations.push_back(inner);
  if (!ok) {
    res.reason = "step " + std::to_string(res.iterations + 1) + ": " + why;
    return false;
  }
  CMG_PETSC_CALL(VecAXPY(x, 1.0, st.delta));
  CMG_PETSC_CALL(VecGetArray(x, &xa));
  for (std::size_t i = 0; i < n; ++i)  // exactly on the bound, not up to round-off
    if (side_[i] != 0) xa[i] = side_[i] < 0 ? lower_[i] : upper_[i];
  CMG_PETSC_CALL(VecRestoreArray(x, &xa));
  return true;
}

// The stop tests before step k on the predicted set (the serial solver's):
// convergence, stagnation, the step limit, cycling. True (reason set) to stop.
bool DistributedPrimalDualActiveSet::stop_before_step(int k, State& st, DistributedPdasResult& res) const {
  const bool exact = options_.inner == DistributedPdasOptions::Inner::direct;
  const double rel = st.f / st.s;
  const std::string state = "‖F‖/s = " + sci(rel) + ", " + std::to_string(st.changes) + " dofs would change side";
  if (k > 1 && st.changes == 0 && rel <= options_.tolerance) {
    res.converged = true;
    res.reason =
        "active set unchanged and KKT residual ‖F‖/s = " + sci(rel) + " <= tolerance " + sci(options_.tolerance);
    return true;
  }
  if (k > 1 && st.changes == 0 && exact) {
    res.reason = "active set unchanged but KKT residual " + state + " above tolerance (inexact reduced solve)";
    return true;
  }
  if (k > options_.max_steps) {
    res.reason = "maximum number of steps (" + std::to_string(options_.max_steps) + ") reached, " + state;
    return true;
  }
  if (st.changes != 0 || k == 1) {
    auto [it, inserted] = st.seen.try_emplace(st.hash, k, 0);
    if (!inserted && (exact || ++it->second.second >= options_.inexact_revisits)) {
      res.reason = "cycling: the active set of step " + std::to_string(k) + " equals that of step " +
                   std::to_string(it->second.first) + " (" + state + ")";
      return true;
    }
  }
  return false;
}

// The inner solve's target ‖r_I‖ of step k (multigrid): the forcing term
// (serial solver, PdasOptions::forcing_max) times ‖F_{k−1}‖, the final
// accuracy for an unchanged set.
double DistributedPrimalDualActiveSet::forcing_target(int k, State& st) const {
  st.eta_prev = solver::eisenstat_walker_forcing(k, st.f, st.f_prev, st.eta_prev, st.changes != 0, options_.forcing_max,
                                                 options_.forcing_gamma, options_.forcing_exponent);
  return std::max(st.eta_prev * st.f, 0.1 * options_.tolerance * st.s);
}

DistributedPdasResult DistributedPrimalDualActiveSet::solve(Vec x) {
  const double t_start = MPI_Wtime();
  const CommunicationCount c0 = CommunicationCount::now();
  const std::size_t n = lower_.size();
  PetscInt local = 0;
  CMG_PETSC_CALL(VecGetLocalSize(x, &local));
  if (static_cast<std::size_t>(local) != n)
    throw std::invalid_argument("DistributedPrimalDualActiveSet::solve: x does not fit the system");
  const bool exact = options_.inner == DistributedPdasOptions::Inner::direct;
  DistributedPdasResult res;
  res.setup_seconds = setup_seconds_;
  State st;
  CMG_PETSC_CALL(VecDuplicate(x, st.lambda.out()));
  CMG_PETSC_CALL(VecDuplicate(x, st.delta.out()));
  auto residual = [&](Vec v, Vec out) {
    CMG_PETSC_CALL(MatMult(system_.A, v, out));
    CMG_PETSC_CALL(VecAYPX(out, -1.0, system_.b));
  };
  auto energy = [&](Vec v) {  // J = −½ xᵀ(b + λ) with A x = b − λ
    PetscScalar xb = 0, xl = 0;
    CMG_PETSC_CALL(VecDot(v, system_.b, &xb));
    CMG_PETSC_CALL(VecDot(v, st.lambda, &xl));
    return -0.5 * (xb + xl);
  };

  // Fixed dofs to their values; s = ‖(b − A x_D)_free‖.
  side_.assign(n, 0);
  {
    PetscScalar* xa = nullptr;
    CMG_PETSC_CALL(VecGetArray(x, &xa));
    for (std::size_t i = 0; i < n; ++i)
      if (system_.fixed[i]) xa[i] = lower_[i];
    CMG_PETSC_CALL(VecRestoreArray(x, &xa));
    Handle<Vec> w;
    CMG_PETSC_CALL(VecDuplicate(x, w.out()));
    CMG_PETSC_CALL(VecGetArray(w, &xa));
    for (std::size_t i = 0; i < n; ++i) xa[i] = system_.fixed[i] ? lower_[i] : 0.0;
    CMG_PETSC_CALL(VecRestoreArray(w, &xa));
    residual(w, st.lambda);
    const PetscScalar* la = nullptr;
    CMG_PETSC_CALL(VecGetArrayRead(st.lambda, &la));
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      if (!system_.fixed[i]) s += la[i] * la[i];
    CMG_PETSC_CALL(VecRestoreArrayRead(st.lambda, &la));
    st.s = std::sqrt(global_sum(s, h_.comm()));
  }
  residual(x, st.lambda);
  st.f = st.f0 = kkt_norm(x, st.lambda);
  if (!(st.s > 0.0)) st.s = st.f > 0.0 ? st.f : 1.0;
  res.scale = st.s;
  st.eta_prev = options_.forcing_max;
  res.kkt.push_back(st.f / st.s);
  res.energies.push_back(energy(x));
  if (!std::isfinite(st.f)) res.reason = "KKT residual of the initial guess is not finite (NaN or inf in b, A or x)";

  for (int k = 1; res.reason.empty(); ++k) {
    predict(x, st.lambda, k > 1, st);
    if (stop_before_step(k, st, res)) break;
    const double target = exact ? 0.0 : forcing_target(k, st);
    res.changes.push_back(st.changes);
    res.active.push_back(st.lower + st.upper);
    side_.swap(st.next);
    if (!solve_step(x, target, st, res)) break;
    residual(x, st.lambda);
    st.f_prev = st.f;
    st.f = kkt_norm(x, st.lambda);
    res.iterations = k;
    res.kkt.push_back(st.f / st.s);
    res.energies.push_back(energy(x));
    if (!std::isfinite(st.f) || st.f > options_.divergence_factor * std::max(st.s, st.f0))
      res.reason = "diverged at step " + std::to_string(k) + ": ‖F‖/s = " + sci(st.f / st.s);
  }
  res.communication = CommunicationCount::now() - c0;
  res.solve_seconds = MPI_Wtime() - t_start;
  return res;
}

}  // namespace cmg::parallel
