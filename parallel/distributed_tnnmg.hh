// TNNMG on a distributed hierarchy: the iteration of solver/tnnmg.hh
// (Gräser & Kornhuber 2009; DESIGN.md "One TNNMG iteration") with its parts
// replaced by their parallel counterparts:
//
//  1. ν₁ projected sweeps: ProcessorBlockGaussSeidel (rank-coloured order:
//     exact Gauß–Seidel, an energy descent on every partition), forward then
//     backward per sweep;
//  2. truncation: the dofs on a bound after the sweeps are frozen — their
//     rows of the finest prolongation dropped, the finest smoother of the
//     cycle leaves them alone (so the cycle is the one on A with their rows
//     and columns cut, without that matrix being formed);
//  3. the linear correction: one V-cycle (or `linear_cycles` CG steps
//     preconditioned by it) of DistributedMultigridSolver on the truncated
//     problem, coarse matrices P̂ᵀAP̂;
//  4. projection of the correction onto the defect box and the exact line
//     search on J along it, step in [0, α_max] (global reductions: two dot
//     products and a min);
//  5. ν₂ projected sweeps.
// Every step is a descent, so J never increases, on any number of ranks
// (checked each iteration and counted in the result).
//
// The truncated hierarchy is recomputed when the frozen set changed, numerically only:
// frozen rows keep their place in the patterns (zero values), so PtAP reuses
// its symbolic product and the coarsest factorisation its analysis, and when
// few flags changed the first coarse matrix is corrected by the changed rows'
// contributions alone (DistributedGalerkinHierarchy).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "parallel/distributed_multigrid.hh"
#include "parallel/monotone_iteration.hh"
#include "parallel/processor_block_gauss_seidel.hh"

namespace cmg::parallel {

struct DistributedTnnmgOptions : MonotoneStopCriterion {
  int pre_smoothing = 1;    ///< ν₁ symmetric projected sweeps
  int post_smoothing = 0;   ///< ν₂
  int cycle_smoothing = 2;  ///< sweeps before and after the coarse correction of the inner cycle
  int cycle_gamma = 1;      ///< the inner cycle: 1 = V, 2 = W
  bool pcg = false;         ///< CG steps preconditioned by the cycle instead of cycles
  int linear_cycles = 1;
};

struct DistributedTnnmgResult : MonotoneHistory {
  std::vector<long> active;    ///< frozen dofs (fixed included) per iteration
  int truncation_updates = 0;  ///< iterations whose frozen set changed (hierarchy recomputed)
  double smoothing_seconds = 0, truncation_seconds = 0, linear_seconds = 0, line_search_seconds = 0;
  CommunicationCount communication;  ///< this rank's, during the solve
};

class DistributedTnnmg {
 public:
  /// The system is lent (it must outlive the solver); lower/upper per owned
  /// dof, lower = upper at the system's fixed dofs. Collective.
  /// (The system lives on h.level(level), −1: the finest; the levels below
  /// it form the cycle.)
  DistributedTnnmg(const DistributedGridHierarchy& h, const DistributedLinearSystem& system, std::vector<double> lower,
                   std::vector<double> upper, DistributedTnnmgOptions options = {}, int level = -1);

  DistributedTnnmg(const DistributedTnnmg&) = delete;  // the cycle refers to truncated_
  DistributedTnnmg& operator=(const DistributedTnnmg&) = delete;

  /// Iterates on x (projected onto the box first). Collective.
  DistributedTnnmgResult solve(Vec x);

 private:
  double energy(Vec x, Vec Ax) const;
  void project(Vec v) const;
  void smooth(Vec x, int sweeps);
  bool truncate(Vec x, bool first_iteration, DistributedTnnmgResult& res);
  double line_search(Vec x, Vec c, Vec r, Vec Ac) const;
  const DistributedGridHierarchy& h_;
  const DistributedLinearSystem& system_;
  std::vector<double> lower_, upper_;
  DistributedTnnmgOptions options_;
  ProcessorBlockGaussSeidel smoother_;
  DistributedLinearSystem truncated_;  // Â (frozen rows and columns zeroed), r̂, the frozen mask
  std::unique_ptr<DistributedMultigridSolver> cycle_;
};

}  // namespace cmg::parallel
