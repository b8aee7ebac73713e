#include "parallel/distributed_multigrid.hh"

#include <petscksp.h>

#include <stdexcept>

namespace cmg::parallel {
namespace {

/// Owned dofs whose diagonal is zero (coarse dofs without a fine neighbour);
/// their diagonal becomes 1.
std::vector<char> decouple_dead_dofs(Mat A) {
  Handle<Vec> diag;
  CMG_PETSC_CALL(MatCreateVecs(A, diag.out(), nullptr));
  CMG_PETSC_CALL(MatGetDiagonal(A, diag));
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(A, &first, &end));
  const PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(diag, &a));
  std::vector<char> dead(end - first, 0);
  for (PetscInt i = 0; i < end - first; ++i) dead[i] = a[i] == 0.0;
  CMG_PETSC_CALL(VecRestoreArrayRead(diag, &a));
  // A zero column of P may leave the diagonal out of PtAP's pattern.
  CMG_PETSC_CALL(MatSetOption(A, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_FALSE));
  for (PetscInt i = 0; i < end - first; ++i)
    if (dead[i]) CMG_PETSC_CALL(MatSetValue(A, first + i, first + i, 1.0, INSERT_VALUES));
  CMG_PETSC_CALL(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
  CMG_PETSC_CALL(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  return dead;
}

}  // namespace

DistributedMultigridSolver::DistributedMultigridSolver(const DistributedGridHierarchy& h,
                                                       const DistributedLinearSystem& system,
                                                       DistributedMultigridOptions options, int level)
    : system_(system), options_(options) {
  const double t0 = MPI_Wtime();
  if (level < 0) level = h.n_levels() - 1;
  if (level >= h.n_levels()) throw std::out_of_range("DistributedMultigridSolver: no such level");
  const int n = level + 1, d = system.block_size;
  P_full_.resize(n);
  P_.resize(n);
  smoothers_.resize(n);
  coarse_.resize(n);
  for (int l = 1; l < n; ++l) {
    P_full_[l] = distributed_prolongation(h, l, d, nullptr, l == n - 1 ? &system.frames : nullptr);
    CMG_PETSC_CALL(MatDuplicate(P_full_[l], MAT_COPY_VALUES, P_[l].out()));
    CMG_PETSC_CALL(MatSetOption(P_[l], MAT_KEEP_NONZERO_PATTERN, PETSC_TRUE));
  }
  update(system.fixed);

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
  auto redundant_lu = [](PC p) {
    CMG_PETSC_CALL(PCSetType(p, PCREDUNDANT));
    KSP inner;
    PC ipc;
    CMG_PETSC_CALL(PCRedundantGetKSP(p, &inner));
    CMG_PETSC_CALL(KSPGetPC(inner, &ipc));
    CMG_PETSC_CALL(PCSetType(ipc, PCLU));
  };
  if (n == 1) {
    redundant_lu(pc);
  } else {
    CMG_PETSC_CALL(PCSetType(pc, PCMG));
    CMG_PETSC_CALL(PCMGSetLevels(pc, n, nullptr));
    CMG_PETSC_CALL(PCMGSetType(pc, PC_MG_MULTIPLICATIVE));
    CMG_PETSC_CALL(PCMGSetCycleType(pc, options.cycle_gamma == 2 ? PC_MG_CYCLE_W : PC_MG_CYCLE_V));
    CMG_PETSC_CALL(PCMGSetGalerkin(pc, PC_MG_GALERKIN_NONE));
    for (int l = 1; l < n; ++l) CMG_PETSC_CALL(PCMGSetInterpolation(pc, l, P_[l]));
    CMG_PETSC_CALL(PCMGSetNumberSmooth(pc, options.smoothing));
    for (int l = 0; l < n; ++l) {
      KSP s;
      PC spc;
      CMG_PETSC_CALL(PCMGGetSmoother(pc, l, &s));
      CMG_PETSC_CALL(KSPSetOperators(s, matrix(l), matrix(l)));
      CMG_PETSC_CALL(KSPGetPC(s, &spc));
      if (l == 0) {
        CMG_PETSC_CALL(KSPSetType(s, KSPPREONLY));
        redundant_lu(spc);
      } else if (options.smoother == LevelSmoother::block_gauss_seidel) {
        smoothers_[l] = std::make_unique<BlockGaussSeidelSmoother>(matrix(l), d);
        smoothers_[l]->as_pcmg_smoother(s);
      } else {
        CMG_PETSC_CALL(KSPSetType(s, KSPRICHARDSON));
        CMG_PETSC_CALL(PCSetType(spc, PCSOR));
      }
    }
  }
  CMG_PETSC_CALL(KSPSetFromOptions(ksp_));  // -contactmg_mpi_ksp_monitor and the like
  CMG_PETSC_CALL(KSPSetUp(ksp_));
  setup_seconds_ = MPI_Wtime() - t0;
}

void DistributedMultigridSolver::update(const std::vector<char>& drop) {
  // Dropped rows keep their place in the pattern (zero values), so every
  // product after the first is numeric only (MAT_REUSE_MATRIX) and the
  // coarsest factorisation keeps its symbolic part.
  std::vector<char> rows = drop;
  for (int l = static_cast<int>(P_.size()) - 1; l >= 1; --l) {
    CMG_PETSC_CALL(MatCopy(P_full_[l], P_[l], SAME_NONZERO_PATTERN));
    PetscInt first = 0, end = 0;
    CMG_PETSC_CALL(MatGetOwnershipRange(P_[l], &first, &end));
    if (static_cast<PetscInt>(rows.size()) != end - first)
      throw std::invalid_argument("DistributedMultigridSolver::update: not one flag per owned dof");
    std::vector<PetscInt> zero;
    for (PetscInt i = 0; i < end - first; ++i)
      if (rows[i]) zero.push_back(first + i);
    CMG_PETSC_CALL(MatZeroRows(P_[l], static_cast<PetscInt>(zero.size()), zero.data(), 0.0, nullptr, nullptr));
    const bool first_time = coarse_[l - 1].get() == nullptr;
    Mat C = coarse_[l - 1].get();
    CMG_PETSC_CALL(MatPtAP(matrix(l), P_[l], first_time ? MAT_INITIAL_MATRIX : MAT_REUSE_MATRIX, PETSC_DEFAULT, &C));
    if (first_time) coarse_[l - 1] = Handle<Mat>(C);
    rows = decouple_dead_dofs(coarse_[l - 1]);
  }
  for (std::size_t l = 1; l < smoothers_.size(); ++l)
    if (smoothers_[l]) smoothers_[l]->update_values(matrix(static_cast<int>(l)));
}

void DistributedMultigridSolver::set_stop_criterion(double tolerance, int max_iterations) {
  options_.tolerance = tolerance;
  options_.max_iterations = max_iterations;
  CMG_PETSC_CALL(KSPSetTolerances(ksp_, tolerance, 0.0, PETSC_DEFAULT, max_iterations));
  CMG_PETSC_CALL(KSPSetResidualHistory(ksp_, nullptr, max_iterations + 1, PETSC_TRUE));
}

Mat DistributedMultigridSolver::matrix(int l) const {
  return l == static_cast<int>(coarse_.size()) - 1 ? system_.A.get() : coarse_.at(l).get();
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
