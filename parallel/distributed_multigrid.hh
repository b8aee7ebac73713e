// Linear multigrid on a distributed hierarchy: the parallel counterpart of
// solver/linear_solver.hh's "mg" and "mg-cg" (the same cycle, the same
// hierarchy), built from PETSc parts:
//
//  * coarse matrices A_{l−1} = P_lᵀ A_l P_l by MatPtAP on ContactMG's own
//    prolongations, the rows of the finest P at Dirichlet dofs dropped, dead
//    coarse dofs decoupled (DistributedGalerkinHierarchy);
//  * smoothing by ContactMG's block Gauß–Seidel (the processor-block
//    Gauß–Seidel of DESIGN.md in the rank-coloured order, exact Gauß–Seidel
//    on any partition: block_gauss_seidel_smoother.hh), or PETSc's
//    pointwise SOR for comparison: `smoothing` forward sweeps before and as
//    many backward ones after the coarse correction (the serial cycle's
//    "symmetric" smoother: a symmetric V-cycle);
//  * the coarsest level gathered onto every rank (PCREDUNDANT) and factorised
//    there (LU), which is exact and cheap while the coarsest level is small.
//
// "mg-cg" is CG preconditioned by one cycle (KSPCG + PCMG), stopped on the
// unpreconditioned relative residual; "mg" the cycles alone (Richardson).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "parallel/block_gauss_seidel_smoother.hh"
#include "parallel/communication.hh"
#include "parallel/distributed_galerkin.hh"
#include "parallel/distributed_system.hh"

namespace cmg::parallel {

/// The smoother of the levels above the coarsest.
enum class LevelSmoother {
  block_gauss_seidel,  ///< BlockGaussSeidelSmoother: d × d blocks, rank-coloured order (the default)
  petsc_sor            ///< PETSc's SOR: pointwise, plain hybrid across ranks
};

struct DistributedMultigridOptions {
  LevelSmoother smoother = LevelSmoother::block_gauss_seidel;
  bool cg = true;           ///< mg-cg; false: mg (Richardson on the cycle)
  int smoothing = 2;        ///< sweeps before (forward) and after (backward) the coarse correction
  int cycle_gamma = 1;      ///< 1 = V-cycle, 2 = W-cycle
  double tolerance = 1e-8;  ///< ‖b − A x‖ ≤ tolerance · ‖b − A x₀‖
  int max_iterations = 100;
};

struct DistributedSolveResult {
  int iterations = 0;
  bool converged = false;
  std::string reason;                  ///< PETSc's converged reason, as text
  std::vector<double> residual_norms;  ///< ‖b − A x_k‖, k = 0..iterations
  double setup_seconds = 0.0, solve_seconds = 0.0;
  CommunicationCount communication;  ///< this rank's, during the solve
};

class DistributedMultigridSolver {
 public:
  /// The system (on h.level(level), −1: the finest; the levels below it form
  /// the cycle) is lent and must outlive the solver. Collective.
  DistributedMultigridSolver(const DistributedGridHierarchy& h, const DistributedLinearSystem& system,
                             DistributedMultigridOptions options = {}, int level = -1);

  /// The fine matrix's values changed (same pattern; fine_values_changed),
  /// or the rows of the finest prolongation to drop (one flag per owned dof:
  /// fixed and frozen dofs) did: the coarse matrices are recomputed,
  /// numerically only (DistributedGalerkinHierarchy::update), and the finest
  /// smoother leaves the dropped dofs alone — so with the fine matrix
  /// unchanged the cycle is the one on the truncated matrix (rows and
  /// columns of the dropped dofs cut) without that matrix being formed,
  /// provided the dropped entries of the right-hand side and of the start
  /// are zero. The next solve refactorises the coarsest matrix. A single
  /// level (no cycle, the direct solve of the system) forms the truncated
  /// matrix: A with the dropped rows and columns replaced by the identity.
  /// Collective.
  void update(const std::vector<char>& drop, bool fine_values_changed = true);
  /// Solves A x = b from x (collective); x's fixed entries hold their values.
  DistributedSolveResult solve(Vec x) const;
  /// Replaces the options' tolerance and max_iterations for the next solves.
  void set_stop_criterion(double tolerance, int max_iterations);
  /// Level l's matrix (l = 0 .. n_levels − 1; the last is the system's).
  Mat matrix(int l) const { return galerkin_.matrix(l); }
  double setup_seconds() const { return setup_seconds_; }

 private:
  const DistributedLinearSystem& system_;
  DistributedMultigridOptions options_;
  DistributedGalerkinHierarchy galerkin_;
  std::vector<std::unique_ptr<BlockGaussSeidelSmoother>> smoothers_;  // [l], l ≥ 1
  Handle<KSP> ksp_;
  Handle<Mat> truncated_;  // a single level: the truncated system matrix, once update() was called
  double setup_seconds_ = 0.0;
};

}  // namespace cmg::parallel
