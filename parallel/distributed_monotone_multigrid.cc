#include "parallel/distributed_monotone_multigrid.hh"

#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "parallel/coarsest_solve.hh"
#include "parallel/distance_to_start.hh"
#include "parallel/local_rows.hh"

namespace cmg::parallel {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

double global_min(double v, MPI_Comm comm) {
  double out = v;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MIN, comm);
  return out;
}

void clamp(Vec v, const std::vector<double>& lo, const std::vector<double>& hi) {
  PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArray(v, &a));
  for (std::size_t i = 0; i < lo.size(); ++i) a[i] = std::clamp(a[i], lo[i], hi[i]);
  CMG_PETSC_CALL(VecRestoreArray(v, &a));
}

}  // namespace

/// A coarse level of the cycle: its correction w, right-hand side f,
/// residual r, obstacles and projected smoother; and the rows of P̂ from the
/// level below into it (prolongation_rows of level l + 1 is P̂_{l+1}).
struct DistributedMonotoneMultigrid::Level {
  Handle<Vec> w, f, r, bound;  // bound: a work vector for the restricted obstacles
  std::vector<double> lo, hi;
  std::unique_ptr<ProcessorBlockGaussSeidel> smoother;
};

DistributedMonotoneMultigrid::DistributedMonotoneMultigrid(const DistributedGridHierarchy& h,
                                                           const DistributedLinearSystem& system,
                                                           std::vector<double> lower, std::vector<double> upper,
                                                           DistributedMonotoneMultigridOptions options, int level)
    : h_(h),
      system_(system),
      lower_(lower),
      upper_(upper),
      options_(options),
      fine_smoother_(system.A, std::move(lower), std::move(upper), RankCoupling::coloured, system.block_size),
      galerkin_(h, system, level),
      frozen_(system.fixed) {
  const int L = galerkin_.n_levels() - 1;
  levels_.resize(L);
  for (int l = 0; l < L; ++l) {
    auto c = std::make_unique<Level>();
    Mat A = galerkin_.matrix(l);
    for (Vec* v : {c->w.out(), c->f.out(), c->r.out(), c->bound.out()}) CMG_PETSC_CALL(MatCreateVecs(A, v, nullptr));
    PetscInt n = 0;
    CMG_PETSC_CALL(MatGetLocalSize(A, &n, nullptr));
    c->lo.assign(n, -inf);
    c->hi.assign(n, inf);
    c->smoother =
        std::make_unique<ProcessorBlockGaussSeidel>(A, c->lo, c->hi, RankCoupling::coloured, system.block_size);
    levels_[l] = std::move(c);
  }
  prolongation_rows_.resize(L + 1);
  monotone_.assign(L + 1, 0);
  for (int l = 1; l <= L; ++l) {
    prolongation_rows_[l] = std::make_unique<LocalRows>(galerkin_.prolongation(l));
    // Kornhuber's max/min rule needs weights in [0, 1] with row sums ≤ 1.
    const LocalRows& P = *prolongation_rows_[l];
    int ok = 1;
    for (int j = 0; j < P.n_rows() && ok; ++j) {
      double sum = 0.0;
      for (PetscInt k = P.start[j]; k < P.start[j + 1]; ++k)
        ok = ok && P.value[k] >= 0 && P.value[k] <= 1 + 1e-12, sum += P.value[k];
      for (PetscInt k = P.off_start[j]; k < P.off_start[j + 1]; ++k)
        ok = ok && P.off_value[k] >= 0 && P.off_value[k] <= 1 + 1e-12, sum += P.off_value[k];
      ok = ok && sum <= 1 + 1e-12;
    }
    MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, h.comm());
    monotone_[l] = static_cast<char>(ok);
  }
  if (L > 0) {
    CMG_PETSC_CALL(KSPCreate(h.comm(), coarsest_.out()));
    CMG_PETSC_CALL(KSPSetOptionsPrefix(coarsest_, "contactmg_mmg_coarse_"));
    CMG_PETSC_CALL(KSPSetOperators(coarsest_, galerkin_.matrix(0), galerkin_.matrix(0)));
    CMG_PETSC_CALL(KSPSetType(coarsest_, KSPPREONLY));
    PC pc;
    CMG_PETSC_CALL(KSPGetPC(coarsest_, &pc));
    use_redundant_direct_solve(pc);
    CMG_PETSC_CALL(KSPSetFromOptions(coarsest_));
  }
}

DistributedMonotoneMultigrid::~DistributedMonotoneMultigrid() = default;

double DistributedMonotoneMultigrid::energy(Vec x, Vec Ax) const {
  PetscScalar xAx = 0, bx = 0;
  CMG_PETSC_CALL(VecDot(x, Ax, &xAx));
  CMG_PETSC_CALL(VecDot(system_.b, x, &bx));
  return 0.5 * xAx - bx;
}

// The obstacles of level l − 1 from the defect obstacles lo ≤ 0 ≤ hi of
// level l through P̂_l: per coarse dof the max/min (or the conservative
// radius) over the fine rows in its support, the rows of other ranks
// combined by the reverse ghost scatter.
void DistributedMonotoneMultigrid::restrict_obstacles(int l, const std::vector<double>& lo,
                                                      const std::vector<double>& hi) {
  LocalRows& P = *prolongation_rows_[l];
  Level& c = *levels_[l - 1];
  const std::size_t nc = c.lo.size();
  const bool monotone = monotone_[l];
  // monotone: (a, b) = (max lo, min hi); conservative: b = min ρ_j, a unused.
  std::vector<double> a(nc, -inf), b(nc, inf), ga(P.n_ghosts(), -inf), gb(P.n_ghosts(), inf);
  for (int j = 0; j < P.n_rows(); ++j) {
    double lj = lo[j], hj = hi[j];
    if (!monotone) {
      double sum = 0.0;
      for (PetscInt k = P.start[j]; k < P.start[j + 1]; ++k) sum += std::abs(P.value[k]);
      for (PetscInt k = P.off_start[j]; k < P.off_start[j + 1]; ++k) sum += std::abs(P.off_value[k]);
      if (sum == 0.0) continue;  // a truncated row
      hj = std::max(0.0, std::min(-lo[j], hi[j])) / sum;
    }
    for (PetscInt k = P.start[j]; k < P.start[j + 1]; ++k) {
      if (P.value[k] == 0.0) continue;  // truncated rows stay in the pattern as zeros
      a[P.column[k]] = std::max(a[P.column[k]], lj);
      b[P.column[k]] = std::min(b[P.column[k]], hj);
    }
    for (PetscInt k = P.off_start[j]; k < P.off_start[j + 1]; ++k) {
      if (P.off_value[k] == 0.0) continue;
      ga[P.off_column[k]] = std::max(ga[P.off_column[k]], lj);
      gb[P.off_column[k]] = std::min(gb[P.off_column[k]], hj);
    }
  }
  auto combine = [&](std::vector<double>& mine, const std::vector<double>& ghosts, InsertMode mode) {
    PetscScalar* v = nullptr;
    CMG_PETSC_CALL(VecGetArray(c.bound, &v));
    std::copy(mine.begin(), mine.end(), v);
    CMG_PETSC_CALL(VecRestoreArray(c.bound, &v));
    P.combine_into_owners(ghosts, c.bound, mode);
    const PetscScalar* r = nullptr;
    CMG_PETSC_CALL(VecGetArrayRead(c.bound, &r));
    std::copy(r, r + nc, mine.begin());
    CMG_PETSC_CALL(VecRestoreArrayRead(c.bound, &r));
  };
  combine(b, gb, MIN_VALUES);
  if (monotone) {
    combine(a, ga, MAX_VALUES);
  } else {
    for (std::size_t I = 0; I < nc; ++I) a[I] = -b[I];
  }
  c.lo.swap(a);
  c.hi.swap(b);
}

void DistributedMonotoneMultigrid::coarse_correction(int l, DistributedMonotoneMultigridResult& res) {
  Level& c = *levels_[l];
  CMG_PETSC_CALL(VecSet(c.w, 0.0));
  c.smoother->set_bounds(c.lo, c.hi);
  auto sweeps = [&](int n, SweepOrder order) {
    for (int s = 0; s < n; ++s) c.smoother->sweep(c.w, c.f, order);
  };
  if (l == 0) {
    const double t0 = MPI_Wtime();
    CMG_PETSC_CALL(KSPSolve(coarsest_, c.f, c.w));  // w* = A_0⁻¹ f
    KSPConvergedReason reason;
    CMG_PETSC_CALL(KSPGetConvergedReason(coarsest_, &reason));
    if (reason < 0)
      throw std::runtime_error(std::string("DistributedMonotoneMultigrid: coarsest solve failed: ") +
                               KSPConvergedReasons[reason]);
    double t = 1.0;
    const PetscScalar* w = nullptr;
    CMG_PETSC_CALL(VecGetArrayRead(c.w, &w));
    for (std::size_t I = 0; I < c.lo.size(); ++I) {
      if (w[I] > c.hi[I])
        t = std::min(t, c.hi[I] / w[I]);
      else if (w[I] < c.lo[I])
        t = std::min(t, c.lo[I] / w[I]);
    }
    CMG_PETSC_CALL(VecRestoreArrayRead(c.w, &w));
    t = global_min(t, h_.comm());
    if (t < 1.0) {
      ++res.cutbacks;
      CMG_PETSC_CALL(VecScale(c.w, std::max(t, 0.0)));
      clamp(c.w, c.lo, c.hi);  // round-off only
      sweeps(options_.coarse_sweeps, SweepOrder::forward);
    }
    res.coarse_seconds += MPI_Wtime() - t0;
    return;
  }
  sweeps(options_.pre_smoothing, SweepOrder::forward);
  CMG_PETSC_CALL(MatMult(galerkin_.matrix(l), c.w, c.r));
  CMG_PETSC_CALL(VecAYPX(c.r, -1.0, c.f));
  CMG_PETSC_CALL(MatMultTranspose(galerkin_.prolongation(l), c.r, levels_[l - 1]->f));
  std::vector<double> lo(c.lo), hi(c.hi);
  const PetscScalar* w = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(c.w, &w));
  for (std::size_t i = 0; i < lo.size(); ++i) lo[i] -= w[i], hi[i] -= w[i];
  CMG_PETSC_CALL(VecRestoreArrayRead(c.w, &w));
  restrict_obstacles(l, lo, hi);
  coarse_correction(l - 1, res);
  CMG_PETSC_CALL(MatMultAdd(galerkin_.prolongation(l), levels_[l - 1]->w, c.w, c.w));
  clamp(c.w, c.lo, c.hi);  // round-off only
  sweeps(options_.post_smoothing, SweepOrder::forward);
}

// N = the dofs on a bound; the truncated hierarchy again when N changed.
bool DistributedMonotoneMultigrid::truncate(Vec x, bool first, DistributedMonotoneMultigridResult& res) {
  long counts[2] = {0, 0};  // |N|, flags flipped
  const PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(x, &a));
  for (std::size_t i = 0; i < lower_.size(); ++i) {
    const char now = a[i] == lower_[i] || a[i] == upper_[i];
    counts[1] += now != frozen_[i] || first;
    counts[0] += now;
    frozen_[i] = now;
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(x, &a));
  MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_LONG, MPI_SUM, h_.comm());
  res.active.push_back(counts[0]);
  if (counts[1] == 0) return false;
  ++res.truncation_updates;
  galerkin_.update(frozen_, false);  // the fine matrix is the same: only rows of P̂ change
  for (auto& c : levels_) c->smoother->update_values();
  for (std::size_t l = 1; l < prolongation_rows_.size(); ++l) prolongation_rows_[l]->refresh();
  return true;
}

DistributedMonotoneMultigridResult DistributedMonotoneMultigrid::solve(Vec x) {
  PetscInt n = 0;
  CMG_PETSC_CALL(VecGetLocalSize(x, &n));
  if (static_cast<std::size_t>(n) != lower_.size())
    throw std::invalid_argument("DistributedMonotoneMultigrid::solve: x does not fit the system");
  const int L = galerkin_.n_levels() - 1;
  clamp(x, lower_, upper_);
  Handle<Vec> Ax, r, x_old, d;
  for (Vec* v : {Ax.out(), r.out(), x_old.out(), d.out()}) CMG_PETSC_CALL(VecDuplicate(x, v));
  DistributedMonotoneMultigridResult res;
  res.monotone_levels.assign(monotone_.begin() + std::min<std::size_t>(1, monotone_.size()), monotone_.end());
  const CommunicationCount c0 = CommunicationCount::now();
  CMG_PETSC_CALL(MatMult(system_.A, x, Ax));
  res.energies.push_back(energy(x, Ax));
  const DistanceToStart distance_to_start(options_.discretization_stop, x, Ax);
  std::vector<double> lo(lower_.size()), hi(upper_.size());
  for (int k = 1; k <= options_.max_iterations; ++k) {
    CMG_PETSC_CALL(VecCopy(x, x_old));
    double t0 = MPI_Wtime();
    for (int s = 0; s < options_.pre_smoothing; ++s) fine_smoother_.sweep(x, system_.b, SweepOrder::forward);
    res.smoothing_seconds += MPI_Wtime() - t0;
    if (L > 0) {
      t0 = MPI_Wtime();
      truncate(x, k == 1, res);
      res.truncation_seconds += MPI_Wtime() - t0;
      CMG_PETSC_CALL(MatMult(system_.A, x, r));
      CMG_PETSC_CALL(VecAYPX(r, -1.0, system_.b));
      CMG_PETSC_CALL(MatMultTranspose(galerkin_.prolongation(L), r, levels_[L - 1]->f));
      const PetscScalar* xa = nullptr;
      CMG_PETSC_CALL(VecGetArrayRead(x, &xa));
      for (std::size_t i = 0; i < lo.size(); ++i) lo[i] = lower_[i] - xa[i], hi[i] = upper_[i] - xa[i];
      CMG_PETSC_CALL(VecRestoreArrayRead(x, &xa));
      restrict_obstacles(L, lo, hi);
      coarse_correction(L - 1, res);
      CMG_PETSC_CALL(MatMultAdd(galerkin_.prolongation(L), levels_[L - 1]->w, x, x));
      clamp(x, lower_, upper_);  // round-off only
    }
    t0 = MPI_Wtime();
    for (int s = 0; s < options_.post_smoothing; ++s) fine_smoother_.sweep(x, system_.b, SweepOrder::forward);
    res.smoothing_seconds += MPI_Wtime() - t0;

    CMG_PETSC_CALL(MatMult(system_.A, x, Ax));
    CMG_PETSC_CALL(VecWAXPY(d, -1.0, x_old, x));
    CMG_PETSC_CALL(MatMult(system_.A, d, r));
    PetscScalar dAd = 0;
    CMG_PETSC_CALL(VecDot(d, r, &dAd));
    const double correction = std::sqrt(std::max(0.0, static_cast<double>(dAd)));
    PetscScalar xAx = 0;
    if (options_.relative_to_iterate) CMG_PETSC_CALL(VecDot(x, Ax, &xAx));
    const double to_start = distance_to_start(x, Ax, d, r);  // 0 without the discretization stop
    if (res.record(k, energy(x, Ax), correction, std::sqrt(std::max(0.0, static_cast<double>(xAx))), to_start,
                   options_))
      break;
  }
  res.communication = CommunicationCount::now() - c0;
  return res;
}

}  // namespace cmg::parallel
