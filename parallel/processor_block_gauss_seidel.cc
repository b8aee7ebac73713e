#include "parallel/processor_block_gauss_seidel.hh"

#include <petscmat.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cmg::parallel {

ProcessorBlockGaussSeidel::ProcessorBlockGaussSeidel(Mat A, std::vector<double> lower, std::vector<double> upper,
                                                     bool l1)
    : rows_(A), lower_(std::move(lower)), upper_(std::move(upper)) {
  const PetscInt n = rows_.n_rows();
  if (static_cast<PetscInt>(lower_.size()) != n || static_cast<PetscInt>(upper_.size()) != n)
    throw std::invalid_argument("ProcessorBlockGaussSeidel: bounds are not one per owned dof");
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(A, &first, &end));
  diag_.assign(n, 0.0);
  for (PetscInt i = 0; i < n; ++i) {
    for (PetscInt k = rows_.start[i]; k < rows_.start[i + 1]; ++k)
      if (rows_.column[k] == i) diag_[i] += rows_.value[k];
    if (l1)
      for (PetscInt k = rows_.off_start[i]; k < rows_.off_start[i + 1]; ++k) diag_[i] += std::abs(rows_.off_value[k]);
    if (!(diag_[i] > 0.0))
      throw std::invalid_argument("ProcessorBlockGaussSeidel: diagonal entry of row " + std::to_string(first + i) +
                                  " is not positive");
    if (!(lower_[i] <= upper_[i]))
      throw std::invalid_argument("ProcessorBlockGaussSeidel: lower > upper at dof " + std::to_string(first + i));
  }
}

double ProcessorBlockGaussSeidel::sweep(Vec x, Vec b, SweepOrder order) {
  const double* ga = rows_.ghosts(x);
  PetscScalar* xa = nullptr;
  const PetscScalar* ba = nullptr;
  CMG_PETSC_CALL(VecGetArray(x, &xa));
  CMG_PETSC_CALL(VecGetArrayRead(b, &ba));
  const int n = n_owned();
  double majorant = 0.0;
  for (int step = 0; step < n; ++step) {
    const int i = order == SweepOrder::forward ? step : n - 1 - step;
    double rho = ba[i];
    for (PetscInt k = rows_.start[i]; k < rows_.start[i + 1]; ++k) rho -= rows_.value[k] * xa[rows_.column[k]];
    for (PetscInt k = rows_.off_start[i]; k < rows_.off_start[i + 1]; ++k)
      rho -= rows_.off_value[k] * ga[rows_.off_column[k]];
    const double updated = std::clamp(xa[i] + rho / diag_[i], lower_[i], upper_[i]);
    const double delta = updated - xa[i];
    majorant += delta * (0.5 * diag_[i] * delta - rho);
    xa[i] = updated;
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(b, &ba));
  CMG_PETSC_CALL(VecRestoreArray(x, &xa));
  return majorant;
}

}  // namespace cmg::parallel
