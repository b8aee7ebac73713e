#include "parallel/distributed_tnnmg.hh"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "parallel/distance_to_start.hh"

namespace cmg::parallel {
namespace {

double global_min(double v, MPI_Comm comm) {
  double out = v;
  if (MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MIN, comm) != MPI_SUCCESS)
    throw std::runtime_error("DistributedTnnmg: MPI_Allreduce failed");
  return out;
}

}  // namespace

DistributedTnnmg::DistributedTnnmg(const DistributedGridHierarchy& h, const DistributedLinearSystem& system,
                                   std::vector<double> lower, std::vector<double> upper,
                                   DistributedTnnmgOptions options, int level)
    : h_(h),
      system_(system),
      lower_(lower),
      upper_(upper),
      options_(options),
      smoother_(system.A, std::move(lower), std::move(upper), RankCoupling::coloured, system.block_size) {
  if (lower_.size() != system.fixed.size())
    throw std::invalid_argument("DistributedTnnmg: bounds are not one per owned dof");
  // The truncated system: A's pattern, values and mask set per iteration.
  truncated_.block_size = system.block_size;
  truncated_.fixed = system.fixed;
  truncated_.frames = system.frames;  // the finest prolongation QᵀP
  truncated_.prolongations = system.prolongations;
  // A itself: the cycle leaves the frozen dofs alone (update(mask, false)),
  // which is the cycle on the truncated matrix without forming it.
  CMG_PETSC_CALL(PetscObjectReference(reinterpret_cast<PetscObject>(system.A.get())));
  truncated_.A = Handle<Mat>(system.A.get());
  CMG_PETSC_CALL(VecDuplicate(system.b, truncated_.b.out()));
  DistributedMultigridOptions mo;
  mo.cg = options_.pcg;
  mo.smoothing = options_.cycle_smoothing;
  mo.cycle_gamma = options_.cycle_gamma;
  mo.tolerance = 0.0;
  mo.max_iterations = options_.linear_cycles;
  cycle_ = std::make_unique<DistributedMultigridSolver>(h, truncated_, mo, level);
}

double DistributedTnnmg::energy(Vec x, Vec Ax) const {
  PetscScalar xAx = 0, bx = 0;
  CMG_PETSC_CALL(VecDot(x, Ax, &xAx));
  CMG_PETSC_CALL(VecDot(system_.b, x, &bx));
  return 0.5 * xAx - bx;
}

void DistributedTnnmg::project(Vec v) const {
  PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArray(v, &a));
  for (std::size_t i = 0; i < lower_.size(); ++i) a[i] = std::clamp(a[i], lower_[i], upper_[i]);
  CMG_PETSC_CALL(VecRestoreArray(v, &a));
}

void DistributedTnnmg::smooth(Vec x, int sweeps) {
  for (int s = 0; s < sweeps; ++s) {
    smoother_.sweep(x, system_.b, SweepOrder::forward);
    smoother_.sweep(x, system_.b, SweepOrder::backward);
  }
}

// Truncation: GS puts constrained dofs exactly on their bounds. The
// truncated hierarchy only when the frozen set changed: once the active set
// has settled, an iteration is a linear multigrid cycle on the same
// matrices (and the coarsest factorisation is kept).
bool DistributedTnnmg::truncate(Vec x, bool first_iteration, DistributedTnnmgResult& res) {
  std::vector<char>& mask = truncated_.fixed;
  long counts[2] = {0, 0};  // frozen dofs, dofs whose flag flipped
  const PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(x, &a));
  for (std::size_t i = 0; i < lower_.size(); ++i) {
    const char now = a[i] == lower_[i] || a[i] == upper_[i];
    counts[1] += now != mask[i] || first_iteration;
    mask[i] = now;
    counts[0] += now;
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(x, &a));
  long totals[2] = {0, 0};
  MPI_Allreduce(counts, totals, 2, MPI_LONG, MPI_SUM, h_.comm());
  res.active.push_back(totals[0]);
  if (totals[1] == 0) return false;
  ++res.truncation_updates;
  return true;
}

// Projection onto the defect box, the largest feasible step, the exact line
// search: J(x + αc) = J(x) − α rᵀc + ½ α² cᵀAc. Returns α (0: no step);
// Ac holds A c.
double DistributedTnnmg::line_search(Vec x, Vec c, Vec r, Vec Ac) const {
  double alpha_max = std::numeric_limits<double>::infinity();
  PetscScalar* ca = nullptr;
  const PetscScalar* xa = nullptr;
  CMG_PETSC_CALL(VecGetArray(c, &ca));
  CMG_PETSC_CALL(VecGetArrayRead(x, &xa));
  for (std::size_t i = 0; i < lower_.size(); ++i) {
    ca[i] = std::clamp(ca[i], lower_[i] - xa[i], upper_[i] - xa[i]);
    if (ca[i] > 0.0)
      alpha_max = std::min(alpha_max, (upper_[i] - xa[i]) / ca[i]);
    else if (ca[i] < 0.0)
      alpha_max = std::min(alpha_max, (lower_[i] - xa[i]) / ca[i]);
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(x, &xa));
  CMG_PETSC_CALL(VecRestoreArray(c, &ca));
  alpha_max = global_min(alpha_max, h_.comm());
  CMG_PETSC_CALL(MatMult(system_.A, c, Ac));
  PetscScalar curvature = 0, slope = 0;
  CMG_PETSC_CALL(VecDot(c, Ac, &curvature));
  CMG_PETSC_CALL(VecDot(r, c, &slope));
  if (!(curvature > 0.0 && slope > 0.0)) return 0.0;
  const double alpha = std::min(slope / curvature, alpha_max);
  CMG_PETSC_CALL(VecAXPY(x, alpha, c));
  project(x);  // round-off only: the step is feasible
  return alpha;
}

DistributedTnnmgResult DistributedTnnmg::solve(Vec x) {
  PetscInt n = 0;
  CMG_PETSC_CALL(VecGetLocalSize(x, &n));
  if (static_cast<std::size_t>(n) != lower_.size())
    throw std::invalid_argument("DistributedTnnmg::solve: x does not fit the system");
  project(x);
  Handle<Vec> Ax, r, c, Ac, x_old, Ax_old, d;
  for (Vec* v : {Ax.out(), r.out(), c.out(), Ac.out(), x_old.out(), Ax_old.out(), d.out()})
    CMG_PETSC_CALL(VecDuplicate(x, v));

  DistributedTnnmgResult res;
  const CommunicationCount c0 = CommunicationCount::now();
  CMG_PETSC_CALL(MatMult(system_.A, x, Ax));
  res.energies.push_back(energy(x, Ax));
  const DistanceToStart distance_to_start(options_.discretization_stop, x, Ax);
  for (int k = 1; k <= options_.max_iterations; ++k) {
    CMG_PETSC_CALL(VecCopy(x, x_old));
    CMG_PETSC_CALL(VecCopy(Ax, Ax_old));
    double t0 = MPI_Wtime();
    smooth(x, options_.pre_smoothing);
    res.smoothing_seconds += MPI_Wtime() - t0;

    t0 = MPI_Wtime();
    const bool changed = truncate(x, k == 1, res);
    // r̂ = b − A x, zero on the frozen dofs.
    CMG_PETSC_CALL(MatMult(system_.A, x, Ax));
    CMG_PETSC_CALL(VecWAXPY(r, -1.0, Ax, system_.b));
    CMG_PETSC_CALL(VecCopy(r, truncated_.b));
    PetscScalar* a = nullptr;
    CMG_PETSC_CALL(VecGetArray(truncated_.b, &a));
    for (PetscInt i = 0; i < n; ++i)
      if (truncated_.fixed[i]) a[i] = 0.0;
    CMG_PETSC_CALL(VecRestoreArray(truncated_.b, &a));
    if (changed) cycle_->update(truncated_.fixed, false);
    res.truncation_seconds += MPI_Wtime() - t0;

    t0 = MPI_Wtime();
    CMG_PETSC_CALL(VecSet(c, 0.0));
    cycle_->solve(c);
    res.linear_seconds += MPI_Wtime() - t0;

    t0 = MPI_Wtime();
    const double alpha = line_search(x, c, r, Ac);
    res.line_search_seconds += MPI_Wtime() - t0;

    t0 = MPI_Wtime();
    smooth(x, options_.post_smoothing);
    res.smoothing_seconds += MPI_Wtime() - t0;

    // A x after the step: A x + α A c when no sweep followed (one matvec
    // less per iteration), else afresh.
    if (options_.post_smoothing == 0)
      CMG_PETSC_CALL(VecAXPY(Ax, alpha, Ac));
    else
      CMG_PETSC_CALL(MatMult(system_.A, x, Ax));
    // ‖x − x_old‖_A with A(x − x_old) = Ax − Ax_old: no matvec (as accurate
    // as x − x_old itself, which cancels the same way near convergence).
    CMG_PETSC_CALL(VecWAXPY(d, -1.0, x_old, x));
    CMG_PETSC_CALL(VecWAXPY(Ac, -1.0, Ax_old, Ax));
    PetscScalar dAd = 0;
    CMG_PETSC_CALL(VecDot(d, Ac, &dAd));
    const double correction = std::sqrt(std::max(0.0, dAd));
    PetscScalar xAx = 0;
    if (options_.relative_to_iterate) CMG_PETSC_CALL(VecDot(x, Ax, &xAx));
    const double to_start = distance_to_start(x, Ax, d, Ac);  // 0 without the discretization stop
    if (res.record(k, energy(x, Ax), correction, std::sqrt(std::max(0.0, static_cast<double>(xAx))), to_start,
                   options_))
      break;
  }
  res.communication = CommunicationCount::now() - c0;
  return res;
}

}  // namespace cmg::parallel
