#include "parallel/processor_block_gauss_seidel.hh"

#include <petscmat.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/projected_gauss_seidel.hh"

namespace cmg::parallel {

ProcessorBlockGaussSeidel::ProcessorBlockGaussSeidel(Mat A, std::vector<double> lower, std::vector<double> upper,
                                                     bool l1, int block_size)
    : A_(A), l1_(l1), block_size_(block_size), rows_(A) {
  if (block_size < 1 || block_size > 3 || rows_.n_rows() % block_size != 0)
    throw std::invalid_argument("ProcessorBlockGaussSeidel: block size " + std::to_string(block_size) +
                                " does not fit the rank's " + std::to_string(rows_.n_rows()) + " rows");
  compute_diagonal();
  set_bounds(std::move(lower), std::move(upper));
}

void ProcessorBlockGaussSeidel::compute_diagonal() {
  const PetscInt n = rows_.n_rows();
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(A_, &first, &end));
  diag_.assign(n, 0.0);
  for (PetscInt i = 0; i < n; ++i) {
    for (PetscInt k = rows_.start[i]; k < rows_.start[i + 1]; ++k)
      if (rows_.column[k] == i) diag_[i] += rows_.value[k];
    if (l1_)
      for (PetscInt k = rows_.off_start[i]; k < rows_.off_start[i + 1]; ++k) diag_[i] += std::abs(rows_.off_value[k]);
    if (!(diag_[i] > 0.0))
      throw std::invalid_argument("ProcessorBlockGaussSeidel: diagonal entry of row " + std::to_string(first + i) +
                                  " is not positive");
  }
  const int d = block_size_;
  if (d == 1) return;
  blocks_.assign(static_cast<std::size_t>(n) * d, 0.0);
  for (PetscInt i = 0; i < n; ++i) {
    const PetscInt node = i / d, a = i % d;
    double* D = blocks_.data() + static_cast<std::size_t>(node) * d * d;
    for (PetscInt k = rows_.start[i]; k < rows_.start[i + 1]; ++k) {
      const PetscInt c = rows_.column[k] - node * d;
      if (c >= 0 && c < d && c != a) D[a * d + c] = rows_.value[k];
    }
    D[a * d + a] = diag_[i];
  }
}

template <int BS>
double ProcessorBlockGaussSeidel::block_sweep(const double* ga, const double* ba, double* xa, SweepOrder order) const {
  const int nodes = n_owned() / BS;
  double majorant = 0.0;
  for (int step = 0; step < nodes; ++step) {
    const int v = order == SweepOrder::forward ? step : nodes - 1 - step;
    double r[BS], before[BS];
    for (int a = 0; a < BS; ++a) {
      const int i = BS * v + a;
      double rho = ba[i];
      for (PetscInt k = rows_.start[i]; k < rows_.start[i + 1]; ++k) rho -= rows_.value[k] * xa[rows_.column[k]];
      for (PetscInt k = rows_.off_start[i]; k < rows_.off_start[i + 1]; ++k)
        rho -= rows_.off_value[k] * ga[rows_.off_column[k]];
      r[a] = rho;
      before[a] = xa[i];
    }
    // r is the residual of A; the step minimises ½δᵀDδ − rᵀδ with D the
    // block plus ℓ1 on its diagonal (blocks_).
    const double* D = blocks_.data() + static_cast<std::size_t>(v) * BS * BS;
    solver::solve_local_box<BS>(D, r, lower_.data() + BS * v, upper_.data() + BS * v, xa + BS * v);
    for (int a = 0; a < BS; ++a) {
      const double da = xa[BS * v + a] - before[a];
      double Dd = 0.0;
      for (int c = 0; c < BS; ++c) Dd += D[a * BS + c] * (xa[BS * v + c] - before[c]);
      majorant += da * (0.5 * Dd - r[a]);
    }
  }
  return majorant;
}

void ProcessorBlockGaussSeidel::update_values() {
  rows_.refresh();
  compute_diagonal();
}

void ProcessorBlockGaussSeidel::set_bounds(std::vector<double> lower, std::vector<double> upper) {
  const std::size_t n = diag_.size();
  if (lower.size() != n || upper.size() != n)
    throw std::invalid_argument("ProcessorBlockGaussSeidel: bounds are not one per owned dof");
  for (std::size_t i = 0; i < n; ++i)
    if (!(lower[i] <= upper[i]))
      throw std::invalid_argument("ProcessorBlockGaussSeidel: lower > upper at owned dof " + std::to_string(i));
  lower_ = std::move(lower);
  upper_ = std::move(upper);
}

double ProcessorBlockGaussSeidel::sweep(Vec x, Vec b, SweepOrder order) {
  const double* ga = rows_.ghosts(x);
  PetscScalar* xa = nullptr;
  const PetscScalar* ba = nullptr;
  CMG_PETSC_CALL(VecGetArray(x, &xa));
  CMG_PETSC_CALL(VecGetArrayRead(b, &ba));
  const int n = n_owned();
  double majorant = 0.0;
  if (block_size_ == 2) majorant = block_sweep<2>(ga, ba, xa, order);
  if (block_size_ == 3) majorant = block_sweep<3>(ga, ba, xa, order);
  for (int step = 0; step < n && block_size_ == 1; ++step) {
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
