// Kornhuber's truncated monotone multigrid on a distributed hierarchy: the
// parallel counterpart of solver/monotone_multigrid.hh ("mmg"; R. Kornhuber,
// Numer. Math. 69 (1994); DESIGN.md "Kornhuber's truncated monotone
// multigrid"), the same V-cycle with its parts replaced by parallel ones:
//
//  1. ν₁ projected sweeps on the finest level (ProcessorBlockGaussSeidel in
//     the rank-coloured order: exact Gauß–Seidel, an energy descent on any
//     partition);
//     N = the dofs on a bound;
//  2. the coarse basis functions truncated at N (DistributedGalerkinHierarchy,
//     recomputed only when N changed; numerically, patterns kept); the defect
//     obstacles lo − x ≤ 0 ≤ hi − x;
//  3. obstacles restricted to each coarser level: monotone (lo_I = max_j lo_j,
//     hi_I = min_j hi_j over the fine dofs j in the support of coarse dof I)
//     where every weight of P̂_l lies in [0, 1] with row sums ≤ 1, else the
//     conservative symmetric rule |w_I| ≤ min_j min(−lo_j, hi_j) / Σ_K |P_jK|
//     (rotated frames: QᵀP has negative weights) — the max/min across ranks
//     by the reverse ghost scatter of P̂'s columns (LocalRows::combine_into_owners);
//  4. on each coarser level projected sweeps within the coarse obstacles,
//     restriction of residual and obstacles, recursion, prolongation, sweeps;
//     on the coarsest level the unconstrained solution (PCREDUNDANT + LU)
//     scaled back to its largest feasible multiple t·w* (t ∈ [0, 1]: J
//     decreases along the segment), then projected sweeps if t < 1;
//  5. x ← x + P̂ w, ν₂ projected sweeps on the finest level.
// All sweeps forward, as the serial default (so that one rank takes the
// serial iterations).
// Every local step minimises J exactly over a feasible set containing the
// current iterate, so J never increases, on every number of ranks (counted
// in the result). Collective throughout.
#pragma once

#include <memory>
#include <vector>

#include "parallel/communication.hh"
#include "parallel/distributed_galerkin.hh"
#include "parallel/local_rows.hh"
#include "parallel/monotone_iteration.hh"
#include "parallel/processor_block_gauss_seidel.hh"

namespace cmg::parallel {

struct DistributedMonotoneMultigridOptions : MonotoneStopCriterion {
  int pre_smoothing = 3, post_smoothing = 3;  ///< projected sweeps on every level
  int coarse_sweeps = 10;                     ///< on the coarsest level when t·w* is cut back
};

struct DistributedMonotoneMultigridResult : MonotoneHistory {
  std::vector<long> active;  ///< |N| (fixed dofs included) per iteration
  int truncation_updates = 0;
  long cutbacks = 0;                  ///< coarsest corrections scaled back (t < 1)
  std::vector<char> monotone_levels;  ///< per level l ≥ 1: the monotone restriction through P̂_l
  double smoothing_seconds = 0, truncation_seconds = 0, coarse_seconds = 0;
  CommunicationCount communication;  ///< this rank's, during the solve
};

class DistributedMonotoneMultigrid {
 public:
  /// As DistributedTnnmg: the system lent, bounds per owned dof (lower =
  /// upper at fixed dofs), the levels 0..level of h. Collective.
  DistributedMonotoneMultigrid(const DistributedGridHierarchy& h, const DistributedLinearSystem& system,
                               std::vector<double> lower, std::vector<double> upper,
                               DistributedMonotoneMultigridOptions options = {}, int level = -1);
  ~DistributedMonotoneMultigrid();
  DistributedMonotoneMultigrid(const DistributedMonotoneMultigrid&) = delete;
  DistributedMonotoneMultigrid& operator=(const DistributedMonotoneMultigrid&) = delete;

  /// Iterates on x (projected onto the box first). Collective.
  DistributedMonotoneMultigridResult solve(Vec x);

 private:
  struct Level;
  void restrict_obstacles(int l, const std::vector<double>& lo, const std::vector<double>& hi);
  void coarse_correction(int l, DistributedMonotoneMultigridResult& res);
  bool truncate(Vec x, bool first, DistributedMonotoneMultigridResult& res);
  double energy(Vec x, Vec Ax) const;

  const DistributedGridHierarchy& h_;
  const DistributedLinearSystem& system_;
  std::vector<double> lower_, upper_;
  DistributedMonotoneMultigridOptions options_;
  ProcessorBlockGaussSeidel fine_smoother_;
  DistributedGalerkinHierarchy galerkin_;
  std::vector<char> frozen_;
  std::vector<std::unique_ptr<Level>> levels_;                 // [l], l < the finest
  std::vector<std::unique_ptr<LocalRows>> prolongation_rows_;  // [l]: P̂_l's rows, l ≥ 1
  std::vector<char> monotone_;                                 // [l]: the max/min rule through P̂_l
  Handle<KSP> coarsest_;
};

}  // namespace cmg::parallel
