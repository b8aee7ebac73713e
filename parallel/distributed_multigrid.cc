#include "parallel/distributed_multigrid.hh"

#include <petscksp.h>

#include <stdexcept>

#include "parallel/coarsest_solve.hh"

namespace cmg::parallel {
DistributedMultigridSolver::DistributedMultigridSolver(const DistributedGridHierarchy& h,
                                                       const DistributedLinearSystem& system,
                                                       DistributedMultigridOptions options, int level)
    : system_(system), options_(options), galerkin_(h, system, level) {
  const double t0 = MPI_Wtime();
  const int n = galerkin_.n_levels(), d = system.block_size;
  smoothers_.resize(n);

  CMG_PETSC_CALL(KSPCreate(h.comm(), ksp_.out()));
  CMG_PETSC_CALL(KSPSetOptionsPrefix(ksp_, "contactmg_mpi_"));
  CMG_PETSC_CALL(KSPSetOperators(ksp_, system.A, system.A));
  CMG_PETSC_CALL(KSPSetType(ksp_, options.cg ? KSPCG : KSPRICHARDSON));
  CMG_PETSC_CALL(KSPSetNormType(ksp_, KSP_NORM_UNPRECONDITIONED));
  CMG_PETSC_CALL(KSPSetInitialGuessNonzero(ksp_, PETSC_TRUE));
  CMG_PETSC_CALL(KSPSetTolerances(ksp_, options.tolerance, 0.0, PETSC_DEFAULT, options.max_iterations));
  CMG_PETSC_CALL(KSPSetResidualHistory(ksp_, nullptr, options.max_iterations + 1, PETSC_TRUE));
  PC pc;
  CMG_PETSC_CALL(KSPGetPC(ksp_, &pc));
  if (n == 1) {
    use_redundant_direct_solve(pc);
  } else {
    CMG_PETSC_CALL(PCSetType(pc, PCMG));
    CMG_PETSC_CALL(PCMGSetLevels(pc, n, nullptr));
    CMG_PETSC_CALL(PCMGSetType(pc, PC_MG_MULTIPLICATIVE));
    CMG_PETSC_CALL(PCMGSetCycleType(pc, options.cycle_gamma == 2 ? PC_MG_CYCLE_W : PC_MG_CYCLE_V));
    CMG_PETSC_CALL(PCMGSetGalerkin(pc, PC_MG_GALERKIN_NONE));
    for (int l = 1; l < n; ++l) CMG_PETSC_CALL(PCMGSetInterpolation(pc, l, galerkin_.prolongation(l)));
    // Distinct smoothers before (forward) and after (backward) the coarse
    // correction, as the serial cycle: a symmetric V-cycle.
    CMG_PETSC_CALL(PCMGSetDistinctSmoothUp(pc));
    CMG_PETSC_CALL(PCMGSetNumberSmooth(pc, options.smoothing));
    for (int l = 0; l < n; ++l) {
      if (l == 0) {
        KSP s;
        PC spc;
        CMG_PETSC_CALL(PCMGGetCoarseSolve(pc, &s));
        CMG_PETSC_CALL(KSPSetOperators(s, matrix(l), matrix(l)));
        CMG_PETSC_CALL(KSPGetPC(s, &spc));
        CMG_PETSC_CALL(KSPSetType(s, KSPPREONLY));
        use_redundant_direct_solve(spc);
        continue;
      }
      if (options.smoother == LevelSmoother::block_gauss_seidel)
        smoothers_[l] = std::make_unique<BlockGaussSeidelSmoother>(matrix(l), d);
      for (const SweepOrder order : {SweepOrder::forward, SweepOrder::backward}) {
        KSP s;
        PC spc;
        if (order == SweepOrder::forward)
          CMG_PETSC_CALL(PCMGGetSmootherDown(pc, l, &s));
        else
          CMG_PETSC_CALL(PCMGGetSmootherUp(pc, l, &s));
        CMG_PETSC_CALL(KSPSetOperators(s, matrix(l), matrix(l)));
        CMG_PETSC_CALL(KSPGetPC(s, &spc));
        // A W-cycle visits a coarse level twice with the same right-hand
        // side: the second pre-smoothing must start from the first visit's
        // result, not from zero (PETSc zeroes a coarse correction itself
        // before its first visit).
        if (order == SweepOrder::forward && l < n - 1) CMG_PETSC_CALL(KSPSetInitialGuessNonzero(s, PETSC_TRUE));
        if (smoothers_[l]) {
          smoothers_[l]->as_pcmg_smoother(s, order);
        } else {
          CMG_PETSC_CALL(KSPSetType(s, KSPRICHARDSON));
          CMG_PETSC_CALL(PCSetType(spc, PCSOR));
          CMG_PETSC_CALL(PCSORSetSymmetric(
              spc, order == SweepOrder::forward ? SOR_LOCAL_FORWARD_SWEEP : SOR_LOCAL_BACKWARD_SWEEP));
        }
      }
    }
  }
  CMG_PETSC_CALL(KSPSetFromOptions(ksp_));  // -contactmg_mpi_ksp_monitor and the like
  CMG_PETSC_CALL(KSPSetUp(ksp_));
  setup_seconds_ = MPI_Wtime() - t0;
}

void DistributedMultigridSolver::update(const std::vector<char>& drop, bool fine_values_changed) {
  galerkin_.update(drop, fine_values_changed);
  if (smoothers_.size() == 1) {
    // No level below to cut the dropped dofs out of: the direct solve gets
    // the truncated matrix itself (the serial TNNMG's single-level solve;
    // with A itself the correction was wrong on the frozen dofs, and the
    // single-level hertz_cylinder took 200+ iterations instead of 3).
    if (!truncated_.get())
      CMG_PETSC_CALL(MatDuplicate(system_.A, MAT_COPY_VALUES, truncated_.out()));
    else
      CMG_PETSC_CALL(MatCopy(system_.A, truncated_, SAME_NONZERO_PATTERN));
    PetscInt first = 0;
    CMG_PETSC_CALL(MatGetOwnershipRange(truncated_, &first, nullptr));
    std::vector<PetscInt> rows;
    for (std::size_t i = 0; i < drop.size(); ++i)
      if (drop[i]) rows.push_back(first + static_cast<PetscInt>(i));
    CMG_PETSC_CALL(
        MatZeroRowsColumns(truncated_, static_cast<PetscInt>(rows.size()), rows.data(), 1.0, nullptr, nullptr));
    CMG_PETSC_CALL(KSPSetOperators(ksp_, truncated_, truncated_));
    return;
  }
  const std::size_t finest = smoothers_.size() - 1;
  for (std::size_t l = 1; l < smoothers_.size(); ++l) {
    if (!smoothers_[l]) continue;
    if (l < finest || fine_values_changed) smoothers_[l]->update_values(matrix(static_cast<int>(l)));
    if (l == finest) smoothers_[l]->set_mask(drop);
  }
}

void DistributedMultigridSolver::set_stop_criterion(double tolerance, int max_iterations) {
  options_.tolerance = tolerance;
  options_.max_iterations = max_iterations;
  CMG_PETSC_CALL(KSPSetTolerances(ksp_, tolerance, 0.0, PETSC_DEFAULT, max_iterations));
  CMG_PETSC_CALL(KSPSetResidualHistory(ksp_, nullptr, max_iterations + 1, PETSC_TRUE));
}

DistributedSolveResult DistributedMultigridSolver::solve(Vec x) const {
  DistributedSolveResult r;
  r.setup_seconds = setup_seconds_;
  const double t0 = MPI_Wtime();
  const CommunicationCount c0 = CommunicationCount::now();
  CMG_PETSC_CALL(KSPSolve(ksp_, system_.b, x));
  r.communication = CommunicationCount::now() - c0;
  r.solve_seconds = MPI_Wtime() - t0;
  PetscInt its = 0, n_hist = 0;
  CMG_PETSC_CALL(KSPGetIterationNumber(ksp_, &its));
  KSPConvergedReason reason;
  CMG_PETSC_CALL(KSPGetConvergedReason(ksp_, &reason));
  const PetscReal* hist = nullptr;
  CMG_PETSC_CALL(KSPGetResidualHistory(ksp_, &hist, &n_hist));
  r.iterations = static_cast<int>(its);
  r.converged = reason > 0;
  r.reason = KSPConvergedReasons[reason];
  r.residual_norms.assign(hist, hist + n_hist);
  return r;
}

}  // namespace cmg::parallel
