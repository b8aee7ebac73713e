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
//  * Coarse dofs left without a fine neighbour ("dead": a zero row of
//    A_{l−1}) get a unit diagonal, and their rows of P̂_{l−1} are dropped,
//    so they neither receive a correction nor reach the levels below (as
//    solver::GalerkinHierarchy does).
#pragma once

#include <vector>

#include "parallel/distributed_system.hh"

namespace cmg::parallel {

class DistributedGalerkinHierarchy {
 public:
  /// Levels 0..level of h (−1: the finest), the system on `level` (lent: it
  /// must outlive this); the finest prolongation in the system's frames.
  /// Built with the system's fixed dofs dropped. Collective.
  DistributedGalerkinHierarchy(const DistributedGridHierarchy& h, const DistributedLinearSystem& system,
                               int level = -1);

  /// The rows of the finest P̂ to drop (one flag per owned dof) changed, or
  /// the fine matrix's values did (same pattern): the coarse matrices are
  /// recomputed, numerically only. Collective.
  void update(const std::vector<char>& drop);

  int n_levels() const { return static_cast<int>(P_.size()); }
  /// Level l's matrix (the finest: the system's).
  Mat matrix(int l) const;
  /// P̂_l: level l−1 → l (l ≥ 1), its dropped rows zero.
  Mat prolongation(int l) const { return P_.at(l).get(); }
  /// The dead dofs of coarse level l (l < the finest), one flag per owned dof.
  const std::vector<char>& dead(int l) const { return dead_.at(l); }

 private:
  const DistributedLinearSystem& system_;
  std::vector<Handle<Mat>> P_full_;  // P_full_[l]: level l−1 → l, [0] empty
  std::vector<Handle<Mat>> P_;       // the same with dropped rows zeroed (pattern kept)
  std::vector<Handle<Mat>> coarse_;  // coarse_[l], l < finest
  std::vector<std::vector<char>> dead_;
};

}  // namespace cmg::parallel
