// Geometric multigrid with Galerkin coarse matrices for SPD systems: the
// linear solver of ContactMG, the preconditioner of CG and the inner solver
// of TNNMG (one V-cycle on the truncated Newton problem; Gräser & Kornhuber
// 2009, Gräser & Sander 2019).
//
// Block Gauss-Seidel smoothing, coarse matrices A_{l−1} = P_lᵀ A_l P_l
// (GalerkinProduct), CHOLMOD on the coarsest level. Dirichlet dofs are
// handled exactly: the rows of P_L at fixed dofs are cut, so no coarse
// correction touches them, and the smoother never changes them.
#pragma once

#include <vector>

#include "solver/gauss_seidel.hh"
#include "solver/hierarchy.hh"
#include "solver/operator.hh"
#include "solver/types.hh"

namespace cmg::solver {

struct MultigridOptions {
  int pre_smoothing = 2, post_smoothing = 2;
  int cycle_gamma = 1;  ///< 1 = V-cycle, 2 = W-cycle
  /// symmetric: forward sweeps before, backward sweeps after the coarse
  /// correction, so that the cycle is a symmetric preconditioner (with equal
  /// pre- and post-smoothing); forward/backward: that direction in both.
  SweepDirection smoother = SweepDirection::symmetric;
  int block_size = 1;
  DirectSolverOptions coarse_solver;
  /// Smoothed-aggregation levels below a large coarsest level (hierarchy.hh).
  AlgebraicCoarsening algebraic;
};

using MultigridTimings = HierarchyTimings;

/// Ownership: the fine matrix A is lent (must outlive the multigrid, values
/// fixed unless update_matrix_values() is called), the prolongations are
/// owned. `fixed` marks the Dirichlet dofs; the matrix is expected to have
/// identity rows/columns there for use with CG, though the multigrid itself
/// never reads those rows. P_l maps level l−1 to l (dof level, already
/// expanded to blocks); an empty list makes the cycle an exact CHOLMOD solve.
///
/// Throws std::runtime_error at construction when the coarsest matrix is not
/// positive definite (typically: the Dirichlet data do not fix the body).
/// Not thread-safe: keeps per-level work vectors.
class LinearMultigrid : public Preconditioner {
 public:
  LinearMultigrid(const Matrix& A, DofMask fixed, std::vector<Matrix> prolongations, MultigridOptions options = {});
  LinearMultigrid(Matrix&&, DofMask, std::vector<Matrix>, MultigridOptions = {}) = delete;  // would dangle

  /// One V- or W-cycle for A x = b on the finest level, starting from x.
  /// Fixed and frozen dofs of x are left unchanged.
  void cycle(const Vector& b, Vector& x);
  /// z = one cycle for A z = r from z = 0 (a symmetric preconditioner for the
  /// default options with pre_smoothing == post_smoothing).
  void apply(const Vector& r, Vector& z) override;

  /// Truncation (TNNMG): the dofs marked in `frozen` are treated like fixed
  /// ones from now on (rows of P_L cut, never smoothed); the coarse matrices
  /// are brought up to date as `mode` says (TruncationUpdate).
  void set_truncation(const DofMask& frozen, TruncationUpdate mode = TruncationUpdate::incremental) {
    h_.set_truncation(frozen, mode);
  }
  /// CG steps with an outdated coarsest factor (DirectSolverOptions::stale_factor_steps).
  void set_stale_factor_steps(int steps) { h_.set_stale_factor_steps(steps); }
  /// The values of A changed (same pattern): recompute the hierarchy.
  void update_matrix_values() { h_.update_fine_values(); }

  int n_levels() const { return h_.n_levels(); }
  const MultigridOptions& options() const { return options_; }
  const MultigridTimings& timings() const { return h_.timings(); }
  const GalerkinHierarchy& hierarchy() const { return h_; }

 private:
  void level_cycle(int l, const Vector& b, Vector& x);
  void smooth(int l, const Vector& b, Vector& x, int sweeps, SweepDirection dir);

  MultigridOptions options_;
  GalerkinHierarchy h_;
  std::vector<Vector> x_, b_, r_;  // per-level work vectors, allocated once
};

}  // namespace cmg::solver
