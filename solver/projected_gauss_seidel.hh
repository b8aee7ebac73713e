// Projected (nonlinear) block Gauss-Seidel for box-constrained quadratic
// minimisation: the smoother of monotone multigrid (Kornhuber 1994) and of
// TNNMG (Gräser & Kornhuber 2009; Gräser & Sander 2019), and a convergent,
// monotone (slow) solver on its own.
//
// For each block i in turn, J is minimised exactly over x_i within its box
// with all other blocks fixed: a d×d (d ≤ 3) bound-constrained quadratic
// problem. Unbounded blocks take the linear Gauss-Seidel step; with one
// bounded component the unconstrained solution is clamped and the others
// re-solved (exact for a single interval constraint); with several bounded
// components all ≤ 3^d free/lower/upper patterns are tried and the feasible
// candidate of least energy is kept (exact, no inner iteration). Components
// that end on a bound are set to it exactly, so that the active set can be
// read off by comparison.
#pragma once

#include "solver/block_diagonal.hh"
#include "solver/box_problem.hh"
#include "solver/gauss_seidel.hh"
#include "solver/loop_solver.hh"

namespace cmg::solver {

/// Exact minimiser of ½ δᵀ D δ − rᵀ δ over lo − x ≤ δ ≤ hi − x, applied as
/// x ← x + δ, for one block of size BS (D row-major BS×BS, SPD on the moving
/// components). Components with lo = hi or a non-positive diagonal entry are
/// left unchanged. If x is infeasible the result is still the exact
/// minimiser over the box.
template <int BS>
void solve_local_box(const double* D, const double* r, const double* lo, const double* hi, double* x);

/// One projected block Gauss-Seidel sweep for min ½xᵀAx − bᵀx, lower ≤ x ≤ upper.
/// D supplies the diagonal blocks (unrestricted, i.e. built without a fixed
/// mask; fixed dofs are those with lower = upper). Every block step does not
/// increase J when D is the exact diagonal of A (or dominates it, as the ℓ1
/// variant does).
template <int BS>
void projected_block_gauss_seidel_sweep(const Matrix& A, const Vector& b, Vector& x, const BlockDiagonal& D,
                                        const Vector& lower, const Vector& upper, SweepDirection dir);

/// Runtime dispatch on block_size ∈ {1, 2, 3}.
void projected_block_gauss_seidel_sweep(int block_size, const Matrix& A, const Vector& b, Vector& x,
                                        const BlockDiagonal& D, const Vector& lower, const Vector& upper,
                                        SweepDirection dir);

extern template void solve_local_box<1>(const double*, const double*, const double*, const double*, double*);
extern template void solve_local_box<2>(const double*, const double*, const double*, const double*, double*);
extern template void solve_local_box<3>(const double*, const double*, const double*, const double*, double*);

struct ProjectedGaussSeidelOptions {
  int sweeps = 1;  ///< sweeps per iterate()
  SweepDirection direction = SweepDirection::forward;
};

/// The projected block GS as an IterationStep on a BoxConstrainedProblem
/// (lent). Expects a feasible x (project it first); keeps it feasible.
class ProjectedBlockGaussSeidel : public IterationStep {
 public:
  explicit ProjectedBlockGaussSeidel(const BoxConstrainedProblem& problem, ProjectedGaussSeidelOptions options = {});
  explicit ProjectedBlockGaussSeidel(BoxConstrainedProblem&&, ProjectedGaussSeidelOptions = {}) = delete;
  void iterate(Vector& x) override;
  std::string name() const override { return "projected block Gauss-Seidel"; }

  /// Replaces the diagonal blocks (e.g. an ℓ1-modified diagonal).
  void set_diagonal(BlockDiagonal D);
  const BlockDiagonal& diagonal() const { return D_; }

 private:
  const BoxConstrainedProblem& problem_;
  ProjectedGaussSeidelOptions options_;
  BlockDiagonal D_;
};

}  // namespace cmg::solver
