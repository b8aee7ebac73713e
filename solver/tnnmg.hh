// Truncated nonsmooth Newton multigrid (TNNMG) for box-constrained quadratic
// problems: Gräser & Kornhuber, Multigrid methods for obstacle problems,
// J. Comput. Math. 27 (2009); Gräser, Sack & Sander (DD18, 2009); Gräser &
// Sander, IMA J. Numer. Anal. 39 (2019) for the general convergence proof.
//
// One iteration (DESIGN.md "One TNNMG iteration"):
//  1. ν₁ projected block GS sweeps;
//  2. truncation: the non-fixed dofs sitting on a bound are frozen (rows and
//     columns of A, rows of the finest prolongation cut);
//  3. the linear correction (a replaceable part, linear_correction.hh): by
//     default one linear multigrid V-cycle on the truncated linear problem
//     for the residual (coarse matrices kept up to date by recomputing only
//     the dirty rows) — or, the inexact solve being free (Gräser & Kornhuber
//     2009, Sec. 4: any correction that the line search makes descending),
//     a few CG steps preconditioned by that cycle;
//  4. projection of c onto the defect box [lo − x, hi − x];
//  5. exact line search on J along the projected correction, step in
//     [0, α_max] (α_max ≥ 1 the largest feasible step);
//  6. ν₂ projected GS sweeps.
// J never increases, so the method converges globally; once the active set
// is fixed it is a linear multigrid method with its level-independent rate.
//
// Parts: the diagonal blocks of the projected smoother (set_diagonal, e.g.
// the ℓ1-modified diagonal of a processor-block smoother, DESIGN.md "Room
// for what comes next") and the linear correction (set_linear_correction)
// can be replaced; the options choose the built-in ones.
#pragma once

#include <memory>
#include <vector>

#include "solver/box_problem.hh"
#include "solver/linear_correction.hh"
#include "solver/linear_multigrid.hh"
#include "solver/loop_solver.hh"
#include "solver/operator.hh"
#include "solver/projected_gauss_seidel.hh"

namespace cmg::solver {

struct TnnmgOptions {
  // Defaults: close to the fastest time-to-solution on 2D obstacle and 2D/3D
  // elastic contact test problems (heavier smoothing lowers the iteration
  // count, not the time).
  int pre_smoothing = 1;   ///< ν₁ nonlinear (projected) GS sweeps
  int post_smoothing = 0;  ///< ν₂ nonlinear GS sweeps after the line search
  SweepDirection smoother = SweepDirection::symmetric;
  /// The inner linear cycle (block_size is taken from the problem).
  MultigridOptions linear;
  /// The built-in linear correction (linear_correction.hh; another one is
  /// given by TNNMG::set_linear_correction): `cycles` linear cycles one after
  /// the other (MultigridCycleCorrection), or as many CG iterations on the
  /// truncated matrix, each preconditioned by one cycle (PcgCorrection;
  /// needs a symmetric cycle: symmetric smoother, pre = post). CG pays where
  /// the cycle's rate is poor on a few modes (P1 elasticity: V-cycle rates
  /// 0.4–0.7 in 3D, with CG about 0.3 per cycle).
  enum class LinearCorrection { cycles, pcg };
  LinearCorrection linear_correction = LinearCorrection::cycles;
  int linear_cycles = 1;  ///< cycles (or preconditioned CG iterations) per iteration
  TruncationUpdate truncation_update = TruncationUpdate::incremental;
  /// After a change of the truncation the coarsest factor is kept: the
  /// coarse solves run CG preconditioned by it, and only one that needs more
  /// than this many steps renews it (DirectSolverOptions::
  /// stale_factor_steps; cycles correction only; 0: a new factor at every
  /// change). On a coarse mesh that resolves the body (data/
  /// hertz_sphere_resolved.toml, level 0) this made the solve about 1.6 ×
  /// faster at the same rate: 4 factorisations of its 2,900-dof coarsest
  /// matrix against 0 and 12 solves with 52 CG steps.
  int coarse_cg_steps = 8;
};

/// Statistics of the last iteration.
struct TnnmgStepInfo {
  long frozen = 0;        ///< frozen (active, non-fixed) dofs
  double step = 0.0;      ///< line-search step α
  double max_step = 0.0;  ///< α_max
  double linear_seconds = 0.0, truncation_seconds = 0.0;
  double smoothing_seconds = 0.0;    ///< pre- and post-smoothing sweeps
  double line_search_seconds = 0.0;  ///< projection, A c, step
};

/// Sums of the per-iteration phase times over all iterations so far, to
/// tell what an iteration spends beyond its sweeps and its linear cycle.
struct TnnmgPhaseTotals {
  double smoothing = 0.0, linear = 0.0, truncation = 0.0, line_search = 0.0;
  int iterations = 0;
};

/// Ownership: the problem is lent (its matrix must outlive the solver), the
/// prolongations P_1..P_L (dof level, blocks expanded), the diagonal blocks
/// and the linear correction are owned. Requires a feasible x
/// (solve_box_loop projects the initial guess). Throws std::runtime_error at
/// construction if the coarse matrix is not positive definite,
/// std::invalid_argument for linear_cycles < 1 or pcg with an unsymmetric
/// cycle.
class TNNMG : public IterationStep {
 public:
  TNNMG(const BoxConstrainedProblem& problem, std::vector<Matrix> prolongations, TnnmgOptions options = {});
  TNNMG(BoxConstrainedProblem&&, std::vector<Matrix>, TnnmgOptions = {}) = delete;  // would dangle
  void iterate(Vector& x) override;
  std::string name() const override { return "TNNMG"; }
  /// A x after iterate() without post-smoothing (b − r from the residual of
  /// the correction, plus α A c from the line search), else null.
  const Vector* product() const override { return options_.post_smoothing == 0 && has_product_ ? &Ax_ : nullptr; }
  /// smoothing, linear_cycle, truncation, line_search (phase_totals()), and
  /// truncation_coarse_factorization: the part of truncation spent
  /// refactorising the coarsest matrix.
  std::vector<std::pair<std::string, double>> phase_seconds() const override;

  /// Replaces the diagonal blocks of the projected smoother (the linear cycle
  /// keeps those of its hierarchy). Every block step still decreases J when
  /// each block D_i dominates A's, i.e. D_i − A_ii is positive semidefinite
  /// (the ℓ1 variant: D_ii + Σ_{j off-process} |A_ij|). Unrestricted blocks,
  /// as BlockDiagonal(A, block_size) reads them. Throws std::invalid_argument
  /// if the block size or the size differs from the problem's.
  void set_diagonal(BlockDiagonal D);
  const BlockDiagonal& diagonal() const { return D_; }
  /// Replaces the linear correction (not null; throws std::invalid_argument).
  void set_linear_correction(std::unique_ptr<LinearCorrection> correction);
  const LinearCorrection& linear_correction() const { return *correction_; }

  const TnnmgStepInfo& last_step() const { return info_; }
  const TnnmgPhaseTotals& phase_totals() const { return totals_; }
  const LinearMultigrid& multigrid() const { return mg_; }
  const TnnmgOptions& options() const { return options_; }

 private:
  void smooth(Vector& x, int sweeps);
  void truncate(const Vector& x);
  void correct(const Vector& x);
  void line_search(Vector& x);

  const BoxConstrainedProblem& problem_;
  TnnmgOptions options_;
  LinearMultigrid mg_;
  BlockDiagonal D_;              // unrestricted diagonal blocks for the projected smoother
  TruncatedOperator truncated_;  // the truncated matrix, for the linear correction
  std::unique_ptr<LinearCorrection> correction_;
  DofMask frozen_;
  Vector r_, c_, Ac_, Ax_;
  bool has_product_ = false;  // Ax_ belongs to the iterate last returned
  TnnmgStepInfo info_;
  TnnmgPhaseTotals totals_;
};

}  // namespace cmg::solver
