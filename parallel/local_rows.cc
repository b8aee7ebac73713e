#include "parallel/local_rows.hh"

#include <petscmat.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace cmg::parallel {

LocalRows::LocalRows(Mat A) : A_(A) {
  refresh();
  Mat Ad, Ao;
  const PetscInt* colmap = nullptr;
  CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, &colmap));
  Handle<IS> ghost_rows;
  CMG_PETSC_CALL(ISCreateGeneral(PETSC_COMM_SELF, n_ghosts_, colmap, PETSC_COPY_VALUES, ghost_rows.out()));
  CMG_PETSC_CALL(VecCreateSeq(PETSC_COMM_SELF, n_ghosts_, ghost_.out()));
  Handle<Vec> model;
  CMG_PETSC_CALL(MatCreateVecs(A, model.out(), nullptr));
  CMG_PETSC_CALL(VecScatterCreate(model, ghost_rows, ghost_, nullptr, scatter_.out()));
}

void LocalRows::release() {
  Mat Ad, Ao;
  const PetscInt* colmap = nullptr;
  MatMPIAIJGetSeqAIJ(A_, &Ad, &Ao, &colmap);
  PetscInt n = 0;
  PetscBool done = PETSC_FALSE;
  if (start) MatRestoreRowIJ(Ad, 0, PETSC_FALSE, PETSC_FALSE, &n, &start, &column, &done);
  if (off_start) MatRestoreRowIJ(Ao, 0, PETSC_FALSE, PETSC_FALSE, &n, &off_start, &off_column, &done);
  if (value) MatSeqAIJRestoreArrayRead(Ad, &value);
  if (off_value) MatSeqAIJRestoreArrayRead(Ao, &off_value);
  start = column = off_start = off_column = nullptr;
  value = off_value = nullptr;
}

void LocalRows::refresh() {
  release();
  Mat Ad, Ao;
  const PetscInt* colmap = nullptr;
  CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(A_, &Ad, &Ao, &colmap));
  // Checked out until the next refresh or the end: for a SeqAIJ without
  // shift or symmetrisation these are the matrix's own arrays (an inode
  // matrix may hand out copies, which the restore frees).
  PetscInt rows = 0, off_rows = 0;
  PetscBool done = PETSC_FALSE;
  CMG_PETSC_CALL(MatGetRowIJ(Ad, 0, PETSC_FALSE, PETSC_FALSE, &rows, &start, &column, &done));
  if (!done) throw std::runtime_error("LocalRows: the matrix gives no CSR (not AIJ)");
  CMG_PETSC_CALL(MatGetRowIJ(Ao, 0, PETSC_FALSE, PETSC_FALSE, &off_rows, &off_start, &off_column, &done));
  if (!done) throw std::runtime_error("LocalRows: the matrix gives no CSR (not AIJ)");
  CMG_PETSC_CALL(MatSeqAIJGetArrayRead(Ad, &value));
  CMG_PETSC_CALL(MatSeqAIJGetArrayRead(Ao, &off_value));
  n_rows_ = static_cast<int>(rows);
  const int n_off = static_cast<int>(off_rows);
  PetscInt ghosts = 0;
  CMG_PETSC_CALL(MatGetSize(Ao, nullptr, &ghosts));
  if (n_off != n_rows_ || (ghost_.get() && ghosts != n_ghosts_))
    throw std::logic_error("LocalRows::refresh: the matrix's pattern changed");
  n_ghosts_ = static_cast<int>(ghosts);
}

LocalRows::~LocalRows() {
  if (read_) VecRestoreArrayRead(ghost_, &read_);
  release();
}

const double* LocalRows::ghosts(Vec x) {
  if (read_) CMG_PETSC_CALL(VecRestoreArrayRead(ghost_, &read_));
  CMG_PETSC_CALL(VecScatterBegin(scatter_, x, ghost_, INSERT_VALUES, SCATTER_FORWARD));
  CMG_PETSC_CALL(VecScatterEnd(scatter_, x, ghost_, INSERT_VALUES, SCATTER_FORWARD));
  CMG_PETSC_CALL(VecGetArrayRead(ghost_, &read_));
  return read_;
}

void LocalRows::combine_into_owners(const std::vector<double>& ghost_values, Vec y, InsertMode mode) {
  if (static_cast<int>(ghost_values.size()) != n_ghosts_)
    throw std::invalid_argument("LocalRows::combine_into_owners: not one value per ghost column");
  if (read_) CMG_PETSC_CALL(VecRestoreArrayRead(ghost_, &read_));
  read_ = nullptr;
  PetscScalar* g = nullptr;
  CMG_PETSC_CALL(VecGetArray(ghost_, &g));
  std::copy(ghost_values.begin(), ghost_values.end(), g);
  CMG_PETSC_CALL(VecRestoreArray(ghost_, &g));
  CMG_PETSC_CALL(VecScatterBegin(scatter_, ghost_, y, mode, SCATTER_REVERSE));
  CMG_PETSC_CALL(VecScatterEnd(scatter_, ghost_, y, mode, SCATTER_REVERSE));
}

}  // namespace cmg::parallel
