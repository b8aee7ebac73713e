// The truncated Galerkin hierarchy of a distributed system: the coarse
// matrices A_{l−1} = P̂_lᵀ A_l P̂_l by MatPtAP on ContactMG's prolongations
// (distributed_prolongation), where P̂ has the rows of the dropped fine dofs
// (Dirichlet dofs; in TNNMG, PDAS and monotone multigrid also the frozen or
// active ones) emptied. What DistributedMultigridSolver cycles on and
// DistributedMonotoneMultigrid restricts the obstacles through.
//
//  * Dropped rows keep their place in the pattern (zero values), so every
//    product after the first is numeric only (MAT_REUSE_MATRIX) and the
//    coarsest factorisation keeps its symbolic part.
//  * When only the dropped rows of the finest P̂ changed (TNNMG's and
//    monotone multigrid's truncation: A itself is the same) and they are
//    few, the first coarse matrix is not multiplied out again but corrected
//    by the contributions of the changed rows, the distributed form of the
//    serial dirty-row update (solver/galerkin.hh):
//        ΔA_c = Σ_{(k,m): a_km ≠ 0, k or m changed} a_km (p̂'_k ⊗ p̂'_m − p̂_k ⊗ p̂_m),
//    p̂_k the old and p̂'_k the new row k of P̂ (either p_k or 0). The owner of
//    a changed k adds the pairs (k, m) and, for unchanged m, (m, k), so each
//    ordered pair is added once on any partition; rows of P at ghost dofs are
//    fetched once. The pairs of one k are summed before they are inserted
//    (p̂'_k ⊗ Σ_m … p̂_m: one outer product per changed row), so that wide
//    rows of P̂ (mortar slave rows) and the stash to other ranks' coarse rows
//    stay cheap. Cost ∝ changed rows × their stencil, against a product
//    over the whole fine matrix (1.16e6-dof Hertz: about 0.5 s per update).
//  * Coarse dofs left without a live fine neighbour ("dead": every fine row
//    of P with a nonzero in their column dropped) get a zero row and column
//    with a unit diagonal, and their rows of P̂_{l−1} are dropped, so they
//    neither receive a correction nor reach the levels below (as
//    solver::GalerkinHierarchy does). Found from the pattern, not from a zero
//    diagonal, so that round-off of the update cannot hide one.
#pragma once

#include <memory>
#include <vector>

#include "parallel/distributed_system.hh"
#include "parallel/local_rows.hh"

namespace cmg::parallel {

class DistributedGalerkinHierarchy {
 public:
  /// Levels 0..level of h (−1: the finest), the system on `level` (lent: it
  /// must outlive this); the finest prolongation in the system's frames.
  /// Built with the system's fixed dofs dropped. Collective.
  DistributedGalerkinHierarchy(const DistributedGridHierarchy& h, const DistributedLinearSystem& system,
                               int level = -1);
  ~DistributedGalerkinHierarchy();

  /// The rows of the finest P̂ to drop (one flag per owned dof) changed, or
  /// the fine matrix's values did (same pattern; then fine_values_changed):
  /// the coarse matrices are recomputed, numerically only. Collective.
  void update(const std::vector<char>& drop, bool fine_values_changed = true);

  int n_levels() const { return static_cast<int>(P_.size()); }
  /// Level l's matrix (the finest: the system's).
  Mat matrix(int l) const;
  /// P̂_l: level l−1 → l (l ≥ 1), its dropped rows zero.
  Mat prolongation(int l) const { return P_.at(l).get(); }
  /// The dead dofs of coarse level l (l < the finest), one flag per owned dof.
  const std::vector<char>& dead(int l) const { return dead_.at(l); }
  /// Updates of the first coarse matrix by changed rows (the rest: products).
  int incremental_updates() const { return incremental_updates_; }

 private:
  struct GhostRows;  // rows of the finest P at the fine matrix's ghost dofs
  void add_changed_rows(const std::vector<char>& old_drop, const std::vector<char>& new_drop);
  void set_rows(const std::vector<char>& old_drop, const std::vector<char>& new_drop);
  std::vector<char> dead_dofs(int l, const std::vector<char>& drop) const;
  void decouple(int l, const std::vector<char>& old_dead, const std::vector<char>& dead);

  const DistributedLinearSystem& system_;
  std::vector<Handle<Mat>> P_full_;  // P_full_[l]: level l−1 → l, [0] empty
  std::vector<Handle<Mat>> P_;       // the same with dropped rows zeroed (pattern kept)
  std::vector<Handle<Mat>> coarse_;  // coarse_[l], l < finest
  std::vector<std::vector<char>> dead_;
  std::vector<std::unique_ptr<LocalRows>> p_rows_;  // [l]: the owned rows of P_full_[l]
  std::vector<char> drop_;                          // the finest rows dropped now
  std::unique_ptr<LocalRows> fine_rows_;            // the finest matrix's rows (created on first use)
  std::unique_ptr<GhostRows> ghost_rows_;
  int incremental_updates_ = 0;
};

}  // namespace cmg::parallel
