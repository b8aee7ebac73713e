#include "parallel/processor_block_gauss_seidel.hh"

#include <petscmat.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/projected_gauss_seidel.hh"
#include "solver/sweep_kernel.hh"

namespace cmg::parallel {

ProcessorBlockGaussSeidel::ProcessorBlockGaussSeidel(Mat A, std::vector<double> lower, std::vector<double> upper,
                                                     RankCoupling coupling, int block_size)
    : A_(A), coupling_(coupling), block_size_(block_size), rows_(A), order_(A, block_size) {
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
    if (coupling_ == RankCoupling::l1)
      for (PetscInt k = rows_.off_start[i]; k < rows_.off_start[i + 1]; ++k) diag_[i] += std::abs(rows_.off_value[k]);
    if (!(diag_[i] > 0.0))
      throw std::invalid_argument("ProcessorBlockGaussSeidel: diagonal entry of row " + std::to_string(first + i) +
                                  " is not positive");
  }
  const int d = block_size_;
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
double ProcessorBlockGaussSeidel::block_step(int v, const double* ga, const double* ba, double* xa,
                                             bool forward) const {
  static_assert(sizeof(PetscInt) == sizeof(int), "the serial kernels take int indices");
  // The rank's own columns by the serial kernel (solver/sweep_kernel.hh:
  // shared column lists of a node's rows), the off-rank ones after.
  const solver::kernel::Csr own(rows_.start, rows_.column, rows_.value);
  double r[BS], before[BS];
  solver::kernel::block_residual<BS>(own, ba, xa, v, r, forward);
  for (int a = 0; a < BS; ++a) {
    const int i = BS * v + a;
    if (ga)
      for (PetscInt k = rows_.off_start[i]; k < rows_.off_start[i + 1]; ++k)
        r[a] -= rows_.off_value[k] * ga[rows_.off_column[k]];
    before[a] = xa[i];
  }
  // r is the residual of A; the step minimises ½δᵀDδ − rᵀδ over the box,
  // D the block (with ℓ1 on its diagonal for RankCoupling::l1).
  const double* D = blocks_.data() + static_cast<std::size_t>(v) * BS * BS;
  if constexpr (BS == 1)
    xa[v] = std::clamp(xa[v] + r[0] / D[0], lower_[v], upper_[v]);
  else
    solver::solve_local_box<BS>(D, r, lower_.data() + BS * v, upper_.data() + BS * v, xa + BS * v);
  double change = 0.0;
  for (int a = 0; a < BS; ++a) {
    const double da = xa[BS * v + a] - before[a];
    double Dd = 0.0;
    for (int c = 0; c < BS; ++c) Dd += D[a * BS + c] * (xa[BS * v + c] - before[c]);
    change += da * (0.5 * Dd - r[a]);
  }
  return change;
}

template <int BS>
double ProcessorBlockGaussSeidel::sweep_blocks(Vec x, Vec b, const std::vector<int>* blocks, const double* ghosts,
                                               SweepOrder order) const {
  PetscScalar* xa = nullptr;
  const PetscScalar* ba = nullptr;
  CMG_PETSC_CALL(VecGetArray(x, &xa));
  CMG_PETSC_CALL(VecGetArrayRead(b, &ba));
  const int n = blocks ? static_cast<int>(blocks->size()) : n_owned() / BS;
  double change = 0.0;
  for (int step = 0; step < n; ++step) {
    const int k = order == SweepOrder::forward ? step : n - 1 - step;
    change += block_step<BS>(blocks ? (*blocks)[k] : k, ghosts, ba, xa, order == SweepOrder::forward);
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(b, &ba));
  CMG_PETSC_CALL(VecRestoreArray(x, &xa));
  return change;
}

template <int BS>
double ProcessorBlockGaussSeidel::typed_sweep(Vec x, Vec b, SweepOrder order) {
  if (coupling_ != RankCoupling::coloured) return sweep_blocks<BS>(x, b, nullptr, rows_.ghosts(x), order);
  double change = 0.0;
  order_.sweep(rows_, x, order == SweepOrder::forward, [&](const std::vector<int>& blocks, const double* ghosts) {
    change += sweep_blocks<BS>(x, b, &blocks, ghosts, order);
  });
  return change;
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
  if (block_size_ == 2) return typed_sweep<2>(x, b, order);
  if (block_size_ == 3) return typed_sweep<3>(x, b, order);
  return typed_sweep<1>(x, b, order);
}

}  // namespace cmg::parallel
