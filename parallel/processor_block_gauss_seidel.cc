#include "parallel/processor_block_gauss_seidel.hh"

#include <petscmat.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cmg::parallel {
namespace {

/// A SeqAIJ block's CSR, copied (PETSc's arrays are only lent).
void copy_csr(Mat M, std::vector<PetscInt>& start, std::vector<PetscInt>& col, std::vector<double>& val) {
  PetscInt n = 0;
  const PetscInt *ia = nullptr, *ja = nullptr;
  PetscBool done = PETSC_FALSE;
  CMG_PETSC_CALL(MatGetRowIJ(M, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  if (!done) throw std::runtime_error("ProcessorBlockGaussSeidel: the matrix gives no CSR (not AIJ)");
  start.assign(ia, ia + n + 1);
  col.assign(ja, ja + ia[n]);
  const PetscScalar* a = nullptr;
  CMG_PETSC_CALL(MatSeqAIJGetArrayRead(M, &a));
  val.assign(a, a + ia[n]);
  CMG_PETSC_CALL(MatSeqAIJRestoreArrayRead(M, &a));
  CMG_PETSC_CALL(MatRestoreRowIJ(M, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
}

}  // namespace

ProcessorBlockGaussSeidel::ProcessorBlockGaussSeidel(Mat A, std::vector<double> lower, std::vector<double> upper,
                                                     bool l1)
    : lower_(std::move(lower)), upper_(std::move(upper)) {
  CMG_PETSC_CALL(PetscObjectGetComm(reinterpret_cast<PetscObject>(A), &comm_));
  Mat Ad, Ao;
  const PetscInt* colmap = nullptr;
  CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, &colmap));
  copy_csr(Ad, d_start_, d_col_, d_val_);
  copy_csr(Ao, o_start_, o_col_, o_val_);
  const PetscInt n = static_cast<PetscInt>(d_start_.size()) - 1;
  if (static_cast<PetscInt>(lower_.size()) != n || static_cast<PetscInt>(upper_.size()) != n)
    throw std::invalid_argument("ProcessorBlockGaussSeidel: bounds are not one per owned dof");
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(A, &first, &end));
  diag_.assign(n, 0.0);
  for (PetscInt i = 0; i < n; ++i) {
    for (PetscInt k = d_start_[i]; k < d_start_[i + 1]; ++k)
      if (d_col_[k] == i) diag_[i] += d_val_[k];
    if (l1)
      for (PetscInt k = o_start_[i]; k < o_start_[i + 1]; ++k) diag_[i] += std::abs(o_val_[k]);
    if (!(diag_[i] > 0.0))
      throw std::invalid_argument("ProcessorBlockGaussSeidel: diagonal entry of row " + std::to_string(first + i) +
                                  " is not positive");
    if (!(lower_[i] <= upper_[i]))
      throw std::invalid_argument("ProcessorBlockGaussSeidel: lower > upper at dof " + std::to_string(first + i));
  }
  // The ghosts: the off-rank columns, in Ao's compressed order.
  PetscInt n_ghost = 0;
  CMG_PETSC_CALL(MatGetSize(Ao, nullptr, &n_ghost));
  Handle<IS> ghost_rows;
  CMG_PETSC_CALL(ISCreateGeneral(PETSC_COMM_SELF, n_ghost, colmap, PETSC_COPY_VALUES, ghost_rows.out()));
  CMG_PETSC_CALL(VecCreateSeq(PETSC_COMM_SELF, n_ghost, ghost_.out()));
  Handle<Vec> model;
  CMG_PETSC_CALL(MatCreateVecs(A, model.out(), nullptr));
  CMG_PETSC_CALL(VecScatterCreate(model, ghost_rows, ghost_, nullptr, scatter_.out()));
}

double ProcessorBlockGaussSeidel::sweep(Vec x, Vec b, SweepOrder order) {
  CMG_PETSC_CALL(VecScatterBegin(scatter_, x, ghost_, INSERT_VALUES, SCATTER_FORWARD));
  CMG_PETSC_CALL(VecScatterEnd(scatter_, x, ghost_, INSERT_VALUES, SCATTER_FORWARD));
  PetscScalar* xa = nullptr;
  const PetscScalar *ba = nullptr, *ga = nullptr;
  CMG_PETSC_CALL(VecGetArray(x, &xa));
  CMG_PETSC_CALL(VecGetArrayRead(b, &ba));
  CMG_PETSC_CALL(VecGetArrayRead(ghost_, &ga));
  const int n = n_owned();
  double majorant = 0.0;
  for (int step = 0; step < n; ++step) {
    const int i = order == SweepOrder::forward ? step : n - 1 - step;
    double rho = ba[i];
    for (PetscInt k = d_start_[i]; k < d_start_[i + 1]; ++k) rho -= d_val_[k] * xa[d_col_[k]];
    for (PetscInt k = o_start_[i]; k < o_start_[i + 1]; ++k) rho -= o_val_[k] * ga[o_col_[k]];
    const double updated = std::clamp(xa[i] + rho / diag_[i], lower_[i], upper_[i]);
    const double delta = updated - xa[i];
    majorant += delta * (0.5 * diag_[i] * delta - rho);
    xa[i] = updated;
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(ghost_, &ga));
  CMG_PETSC_CALL(VecRestoreArrayRead(b, &ba));
  CMG_PETSC_CALL(VecRestoreArray(x, &xa));
  double total = 0.0;
  if (MPI_Allreduce(&majorant, &total, 1, MPI_DOUBLE, MPI_SUM, comm_) != MPI_SUCCESS)
    throw std::runtime_error("ProcessorBlockGaussSeidel: MPI_Allreduce failed");
  return total;
}

}  // namespace cmg::parallel
