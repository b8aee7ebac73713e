// The Galerkin hierarchy of (possibly truncated) multigrid methods: level
// matrices A_{l-1} = P̂_lᵀ A_l P̂_l, their block diagonals and the coarsest
// factorisation, plus the restriction/prolongation with truncation applied.
//
// Shared by LinearMultigrid, TNNMG (Gräser & Kornhuber 2009; Gräser & Sander
// 2019) and Kornhuber's truncated monotone multigrid (Kornhuber 1994). In the
// truncated methods the rows of the finest prolongation at the frozen
// (active) dofs are cut: P̂_L = P_L with those rows zeroed, and since P̂_L's
// rows vanish there, P̂_Lᵀ Â P̂_L = P̂_Lᵀ A P̂_L, so Â is never formed. The
// frozen set lives near the contact surface and changes little from one
// iteration to the next, so set_truncation() touches only what the changed
// dofs change: by default as exact rank-two changes per changed dof, carried
// down the levels (TruncationUpdate::incremental, GalerkinProduct::
// update_mask_changes and apply_changes), or by recomputing the coarse rows
// that depend on them ("dirty rows"): on level L−1 the coarse support of the
// A-neighbourhood of the changed dofs, below that the coarse support of the
// dirty set of the level above.
//
// A change of the truncation changes the coarsest matrix too; with
// DirectSolverOptions::stale_factor_steps its factor is renewed only when CG
// preconditioned by the old factor no longer reaches the tolerance in that
// many steps (coarse_correct()).
//
// Dead coarse dofs: a coarse basis function whose fine children are all
// frozen is zero; so is one whose column of P_l is zero to begin with (the
// mortar basis change removes the coarse glued slave dofs that way,
// transfer/basis_change.hh, "Coarse levels"). Both are found the same way,
// by a zero coarse diagonal p̂_Iᵀ A p̂_I (the pattern always has the
// diagonal); the row of the coarse matrix vanishes and gets a unit diagonal
// (so that smoothers and CHOLMOD see an SPD matrix). Such dofs are masked in
// the next coarser product so the artificial 1 never propagates.
#pragma once

#include <memory>
#include <vector>

#include "solver/block_diagonal.hh"
#include "solver/direct_solver.hh"
#include "solver/galerkin.hh"
#include "solver/smoothed_aggregation.hh"
#include "solver/types.hh"

namespace cmg::solver {

/// How set_truncation() brings the coarse matrices up to date.
enum class TruncationUpdate {
  /// per level the cheaper (by an estimate of the entries either visits)
  /// of rank_two and dirty_rows: rank-two changes while the changes are
  /// few, dirty rows from the level on where a dirty set is smaller than
  /// the changes carried down (the default)
  incremental,
  /// every level by the exact rank-two changes that the changed fine dofs
  /// cause (GalerkinProduct::update_mask_changes, apply_changes)
  rank_two,
  dirty_rows,  ///< recompute the coarse rows affected by the change, on every level
  full         ///< recompute every level (for comparison and testing)
};

/// The parameter-file spelling: "incremental", "rank-two", "dirty-rows", "full".
const char* name(TruncationUpdate u);

struct HierarchyTimings {
  double galerkin_seconds = 0.0;                ///< coarse matrices at setup
  double factorization_seconds = 0.0;           ///< CHOLMOD analysis + factorisation at setup
  double smoother_setup_seconds = 0.0;          ///< block diagonals at setup
  double truncation_seconds = 0.0;              ///< all set_truncation() calls so far
  long truncation_updates = 0;                  ///< number of set_truncation() calls that changed something
  long rows_recomputed = 0;                     ///< coarse rows recomputed by those calls (all levels)
  long rows_updated = 0;                        ///< coarse rows changed by rank-two updates (incremental, all levels)
  long regularized_coarse_factorizations = 0;   ///< coarse matrices with dependent truncated functions (shifted)
  long coarse_refactorizations = 0;             ///< coarsest factorisations after setup (truncation, new values)
  double coarse_refactorization_seconds = 0.0;  ///< their time (part of truncation_seconds in TNNMG)
  long stale_coarse_solves = 0;                 ///< coarse solves by CG with an earlier factor
  long stale_coarse_steps = 0;                  ///< CG steps of those
  double stale_coarse_seconds = 0.0;            ///< their time (part of the cycles in TNNMG)
};

/// Algebraic levels below the coarsest given level (smoothed_aggregation.hh):
/// added while the coarsest matrix has more than max_coarsest_dofs dofs and
/// the near-null space of that level (its rigid-body modes in the solver's
/// coordinates, or constants) is given.
struct AlgebraicCoarsening {
  int max_coarsest_dofs = 0;                         ///< 0: none
  std::shared_ptr<const Eigen::MatrixXd> near_null;  ///< coarsest given level's dofs × modes
  AggregationOptions aggregation;
};

/// Levels are numbered 0 (coarsest) .. L (finest); P_l maps level l−1 to l.
///
/// Ownership: the fine matrix is lent and must outlive the hierarchy (its
/// values may change only through update_fine_values()); prolongations are
/// owned. `fixed` marks Dirichlet dofs of the finest level: their rows of P_L
/// are removed for good, so no coarse correction ever touches them. The
/// matrix values in fixed rows and columns are never read by the coarse
/// levels.
///
/// Throws std::runtime_error if the coarsest matrix cannot be factorised.
class GalerkinHierarchy {
 public:
  GalerkinHierarchy(const Matrix& fine, DofMask fixed, std::vector<Matrix> prolongations, int block_size,
                    DirectSolverOptions coarse_options = {}, const AlgebraicCoarsening& algebraic = {});
  GalerkinHierarchy(Matrix&&, DofMask, std::vector<Matrix>, int, DirectSolverOptions = {}) = delete;  // would dangle

  int finest() const { return static_cast<int>(products_.size()) - 1; }
  int n_levels() const { return finest() + 1; }
  int block_size() const { return bs_; }
  /// Levels 1..algebraic_levels() are smoothed-aggregation levels (their
  /// prolongations P_1..P_k), the ones above come from the caller.
  int algebraic_levels() const { return algebraic_levels_; }
  const Matrix& matrix(int l) const;
  /// P_l (l = 1..L) without truncation by the frozen set (P_L without the fixed rows).
  const Matrix& prolongation(int l) const { return products_[l].prolongation(); }
  /// P_lᵀ as CSR (same truncation caveat).
  const Matrix& restriction(int l) const { return products_[l].restriction(); }
  /// Block diagonal of level l; on the finest level restricted to mask(L).
  const BlockDiagonal& diagonal(int l) const { return diag_[l]; }
  /// Dofs of level l whose row of P_l counts as zero: on the finest level the
  /// fixed and frozen dofs, on coarser levels the dead ones.
  const DofMask& mask(int l) const { return mask_[l]; }
  const DofMask& fixed() const { return fixed_; }

  /// Freezes the finest-level dofs marked in `frozen` (in addition to the
  /// fixed ones) and brings all levels up to date.
  void set_truncation(const DofMask& frozen, TruncationUpdate mode = TruncationUpdate::incremental);
  /// The fine matrix values changed (same pattern): recompute everything.
  void update_fine_values();

  /// rc = P̂_lᵀ r (rows of P_l masked on level l skipped). rc is resized.
  void restrict_vector(int l, const Vector& r, Vector& rc) const;
  /// x += P̂_l xc (masked dofs of level l left unchanged).
  void prolongate_add(int l, const Vector& xc, Vector& x) const;
  /// x += A_0⁻¹ (b − A_0 x) on the coarsest level (masked dofs unchanged if
  /// L = 0). After a truncation change with DirectSolverOptions::
  /// stale_factor_steps > 0, A_0⁻¹ is CG preconditioned by the last factor
  /// (to a relative residual of stale_factor_tolerance), and the factor is
  /// renewed only when that CG needs more steps.
  void coarse_correct(const Vector& b, Vector& x);
  /// Changes DirectSolverOptions::stale_factor_steps from now on (0 renews
  /// an outdated factor at once).
  void set_stale_factor_steps(int steps);

  const HierarchyTimings& timings() const { return timings_; }

 private:
  Matrix& coarse_result(int l);  // writable matrix of coarse level l < L
  void build_level(int l, Matrix&& P);
  void add_algebraic_levels(const AlgebraicCoarsening& algebraic);
  void fix_dead_rows(int l, std::span<const int> rows);
  void refactorize();
  void coarsest_changed();
  bool stale_factor_solve(const Matrix& A0, const Vector& r, Vector& c);
  bool coarse_functions_dependent() const;
  void recompute_all();
  void dirty_update(const std::vector<int>& changed, TruncationUpdate mode);
  bool incremental_update(const std::vector<int>& changed, bool choose);
  void dead_transitions(int l, std::span<const int> flipped, std::vector<int>& revived, std::vector<int>& dying);
  void propagate_dirty(int l, std::vector<int> dirty);
  void support(int l, std::span<const int> fine_rows, std::vector<int>& coarse_rows);
  /// Appends to `out` the A_l-neighbours of `dofs` not in it yet.
  void neighbourhood(int l, std::span<const int> dofs, std::vector<int>& out);
  bool dirty_rows_cheaper(int l, size_t n_dirty, const RankTwoChanges& changes, size_t n_flips) const;
  double entries_per_dirty_row(int l) const;

  const Matrix* fine_;
  DofMask fixed_;
  int bs_;
  int algebraic_levels_ = 0;
  std::vector<GalerkinProduct> products_;  // products_[l] builds A_{l−1}; [0] unused
  std::vector<DofMask> mask_;
  std::vector<std::vector<int>> diag_pos_;  // position of the diagonal entry per row, l < L
  std::vector<BlockDiagonal> diag_;
  Matrix single_level_;  // L = 0: the fine matrix with identity rows at masked dofs
  DirectSolver coarse_;
  std::vector<std::vector<unsigned char>> marker_;
  std::vector<double> dirty_entries_;  // per level: entries recomputed by dirty rows before its rank-two set-up
  Vector coarse_r_, coarse_c_;
  int stale_steps_ = 0;
  bool stale_ = false;  // A_0 changed since the factor was computed
  HierarchyTimings timings_;
};

}  // namespace cmg::solver
