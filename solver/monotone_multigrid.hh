// Kornhuber's truncated monotone multigrid ("standard monotone multigrid")
// for box-constrained quadratic problems: R. Kornhuber, Monotone multigrid
// methods for elliptic variational inequalities I, Numer. Math. 69 (1994);
// see also Gräser & Kornhuber, J. Comput. Math. 27 (2009). Kept beside TNNMG
// for comparison studies.
//
// One V-cycle (DESIGN.md "Kornhuber's truncated monotone multigrid"):
//  1. ν₁ projected block GS sweeps on the finest level; N = active dofs;
//  2. coarse basis functions truncated at N (rows of P_L cut, coarse matrices
//     by the same dirty-row Galerkin updates as TNNMG); defect obstacles
//     lo − x ≤ 0 ≤ hi − x on the finest level;
//  3. obstacles restricted to each coarser level so that any coarse
//     correction inside them keeps the fine iterate feasible;
//  4. on each coarser level: projected GS within the coarse obstacles,
//     restriction of residual and updated obstacles, recursion, prolongation,
//     projected GS again;
//  5. x ← x + P̂ w, ν₂ projected GS sweeps on the finest level.
// Every local step minimises J exactly over a feasible set containing the
// current iterate, so J never increases.
//
// Obstacle restriction. Monotone (Kornhuber 1994): lo_I = max_j lo_j,
// hi_I = min_j hi_j over the fine dofs j in the support of coarse function I;
// valid when the prolongation weights lie in [0, 1] with row sums ≤ 1 (nodal
// P1 interpolation). For rotated vector dofs (contact after the basis change)
// the weights can be negative; then the conservative symmetric rule
// |w_I| ≤ ρ_I = min_j min(−lo_j, hi_j) / Σ_K |P_jK| is used, which keeps
// |(P w)_j| ≤ min(−lo_j, hi_j). It is more restrictive (one-sided contact
// bounds become two-sided on coarse levels) and slows the method down, but
// stays monotone; TNNMG does not need it because it projects and line-searches.
//
// Coarsest level: the unconstrained CHOLMOD solution w* is scaled back to the
// largest feasible multiple t·w* (t ∈ [0, 1]: J decreases along the segment),
// followed, if t < 1, by projected GS sweeps.
#pragma once

#include <vector>

#include "solver/box_problem.hh"
#include "solver/hierarchy.hh"
#include "solver/loop_solver.hh"
#include "solver/projected_gauss_seidel.hh"

namespace cmg::solver {

enum class ObstacleRestriction {
  automatic,    ///< monotone where the weights allow it, else conservative (per level)
  monotone,     ///< Kornhuber's max/min rule; throws if the weights are not in [0, 1]
  conservative  ///< the symmetric rule with absolute row sums
};

struct MonotoneMultigridOptions {
  int pre_smoothing = 3, post_smoothing = 3;  ///< projected GS sweeps on every level
  SweepDirection smoother = SweepDirection::forward;
  int coarse_sweeps = 10;  ///< projected GS on the coarsest level when t·w* is cut back
  ObstacleRestriction restriction = ObstacleRestriction::automatic;
  TruncationUpdate truncation_update = TruncationUpdate::incremental;
  DirectSolverOptions coarse_solver;
};

/// Ownership: the problem is lent (its matrix must outlive the solver), the
/// prolongations and the diagonal blocks are owned. Requires a feasible x.
/// With no prolongations it reduces to projected GS.
class TruncatedMonotoneMultigrid : public IterationStep {
 public:
  TruncatedMonotoneMultigrid(const BoxConstrainedProblem& problem, std::vector<Matrix> prolongations,
                             MonotoneMultigridOptions options = {});
  TruncatedMonotoneMultigrid(BoxConstrainedProblem&&, std::vector<Matrix>,
                             MonotoneMultigridOptions = {}) = delete;  // would dangle
  void iterate(Vector& x) override;
  std::string name() const override { return "truncated monotone multigrid"; }

  /// Replaces the diagonal blocks of the finest-level projected smoother
  /// (e.g. the ℓ1-modified diagonal of a processor-block smoother, DESIGN.md
  /// "Room for what comes next"); the coarse levels keep the diagonals of
  /// the truncated hierarchy. Every block step still decreases J when each
  /// block D_i dominates A's (D_i − A_ii positive semidefinite). Unrestricted
  /// blocks, as BlockDiagonal(A, block_size) reads them. Throws
  /// std::invalid_argument if the block size or the size differs from the
  /// problem's.
  void set_diagonal(BlockDiagonal D);
  const BlockDiagonal& diagonal() const { return D_; }

  const GalerkinHierarchy& hierarchy() const { return h_; }
  /// Whether level l−1 gets its obstacles by the monotone rule (else conservative).
  bool monotone_restriction(int l) const { return monotone_[l]; }
  /// Coarsest-level solves whose unconstrained solution had to be cut back.
  long coarse_cutbacks() const { return cutbacks_; }

 private:
  void coarse_correction(int l);
  void restrict_obstacles(int l, const Vector& lo, const Vector& hi, Vector& lo_c, Vector& hi_c) const;
  void smooth(int l, const Vector& f, Vector& w, const Vector& lo, const Vector& hi, int sweeps);

  const BoxConstrainedProblem& problem_;
  MonotoneMultigridOptions options_;
  GalerkinHierarchy h_;
  BlockDiagonal D_;  // unrestricted diagonal of the fine matrix
  std::vector<char> monotone_;
  std::vector<std::vector<double>> row_abs_sum_;  // Σ_K |P_jK| per fine dof j (conservative rule)
  DofMask frozen_;
  std::vector<Vector> w_, f_, r_, lo_, hi_, lo_tmp_, hi_tmp_;
  long cutbacks_ = 0;
};

}  // namespace cmg::solver
