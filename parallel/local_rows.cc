#include "parallel/local_rows.hh"

#include <petscmat.h>

#include <stdexcept>

namespace cmg::parallel {
namespace {

/// A SeqAIJ block's CSR, copied (PETSc's arrays are only lent).
void copy_csr(Mat M, std::vector<PetscInt>& start, std::vector<PetscInt>& col, std::vector<double>& val) {
  PetscInt n = 0;
  const PetscInt *ia = nullptr, *ja = nullptr;
  PetscBool done = PETSC_FALSE;
  CMG_PETSC_CALL(MatGetRowIJ(M, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  if (!done) throw std::runtime_error("LocalRows: the matrix gives no CSR (not AIJ)");
  start.assign(ia, ia + n + 1);
  col.assign(ja, ja + ia[n]);
  const PetscScalar* a = nullptr;
  CMG_PETSC_CALL(MatSeqAIJGetArrayRead(M, &a));
  val.assign(a, a + ia[n]);
  CMG_PETSC_CALL(MatSeqAIJRestoreArrayRead(M, &a));
  CMG_PETSC_CALL(MatRestoreRowIJ(M, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
}

}  // namespace

LocalRows::LocalRows(Mat A) {
  Mat Ad, Ao;
  const PetscInt* colmap = nullptr;
  CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, &colmap));
  copy_csr(Ad, start, column, value);
  copy_csr(Ao, off_start, off_column, off_value);
  PetscInt n_ghost = 0;
  CMG_PETSC_CALL(MatGetSize(Ao, nullptr, &n_ghost));
  Handle<IS> ghost_rows;
  CMG_PETSC_CALL(ISCreateGeneral(PETSC_COMM_SELF, n_ghost, colmap, PETSC_COPY_VALUES, ghost_rows.out()));
  CMG_PETSC_CALL(VecCreateSeq(PETSC_COMM_SELF, n_ghost, ghost_.out()));
  Handle<Vec> model;
  CMG_PETSC_CALL(MatCreateVecs(A, model.out(), nullptr));
  CMG_PETSC_CALL(VecScatterCreate(model, ghost_rows, ghost_, nullptr, scatter_.out()));
}

void LocalRows::refresh(Mat A) {
  Mat Ad, Ao;
  const PetscInt* colmap = nullptr;
  CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, &colmap));
  std::vector<PetscInt> s, c;
  for (auto [M, values] : {std::pair{Ad, &value}, std::pair{Ao, &off_value}}) {
    const std::size_t before = values->size();
    copy_csr(M, s, c, *values);
    if (values->size() != before) throw std::logic_error("LocalRows::refresh: the pattern changed");
  }
}

LocalRows::~LocalRows() {
  if (read_) VecRestoreArrayRead(ghost_, &read_);
}

const double* LocalRows::ghosts(Vec x) {
  if (read_) CMG_PETSC_CALL(VecRestoreArrayRead(ghost_, &read_));
  CMG_PETSC_CALL(VecScatterBegin(scatter_, x, ghost_, INSERT_VALUES, SCATTER_FORWARD));
  CMG_PETSC_CALL(VecScatterEnd(scatter_, x, ghost_, INSERT_VALUES, SCATTER_FORWARD));
  CMG_PETSC_CALL(VecGetArrayRead(ghost_, &read_));
  return read_;
}

}  // namespace cmg::parallel
