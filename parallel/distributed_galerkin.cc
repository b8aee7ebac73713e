#include "parallel/distributed_galerkin.hh"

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

DistributedGalerkinHierarchy::DistributedGalerkinHierarchy(const DistributedGridHierarchy& h,
                                                           const DistributedLinearSystem& system, int level)
    : system_(system) {
  if (level < 0) level = h.n_levels() - 1;
  if (level >= h.n_levels()) throw std::out_of_range("DistributedGalerkinHierarchy: no such level");
  const int n = level + 1, d = system.block_size;
  P_full_.resize(n);
  P_.resize(n);
  coarse_.resize(n);
  dead_.resize(n);
  for (int l = 1; l < n; ++l) {
    P_full_[l] = distributed_prolongation(h, l, d, nullptr, l == n - 1 ? &system.frames : nullptr);
    CMG_PETSC_CALL(MatDuplicate(P_full_[l], MAT_COPY_VALUES, P_[l].out()));
    CMG_PETSC_CALL(MatSetOption(P_[l], MAT_KEEP_NONZERO_PATTERN, PETSC_TRUE));
  }
  update(system.fixed);
}

void DistributedGalerkinHierarchy::update(const std::vector<char>& drop) {
  std::vector<char> rows = drop;
  for (int l = n_levels() - 1; l >= 1; --l) {
    CMG_PETSC_CALL(MatCopy(P_full_[l], P_[l], SAME_NONZERO_PATTERN));
    PetscInt first = 0, end = 0;
    CMG_PETSC_CALL(MatGetOwnershipRange(P_[l], &first, &end));
    if (static_cast<PetscInt>(rows.size()) != end - first)
      throw std::invalid_argument("DistributedGalerkinHierarchy::update: not one flag per owned dof");
    std::vector<PetscInt> zero;
    for (PetscInt i = 0; i < end - first; ++i)
      if (rows[i]) zero.push_back(first + i);
    CMG_PETSC_CALL(MatZeroRows(P_[l], static_cast<PetscInt>(zero.size()), zero.data(), 0.0, nullptr, nullptr));
    const bool first_time = coarse_[l - 1].get() == nullptr;
    Mat C = coarse_[l - 1].get();
    CMG_PETSC_CALL(MatPtAP(matrix(l), P_[l], first_time ? MAT_INITIAL_MATRIX : MAT_REUSE_MATRIX, PETSC_DEFAULT, &C));
    if (first_time) coarse_[l - 1] = Handle<Mat>(C);
    dead_[l - 1] = decouple_dead_dofs(coarse_[l - 1]);
    rows = dead_[l - 1];
  }
}

Mat DistributedGalerkinHierarchy::matrix(int l) const {
  return l == n_levels() - 1 ? system_.A.get() : coarse_.at(l).get();
}

}  // namespace cmg::parallel
