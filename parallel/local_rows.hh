// A rank's rows of a MATMPIAIJ matrix as plain CSR arrays — the diagonal
// block (the owned columns, numbered locally) and the off-rank block (its
// columns numbered by their place in the ghost vector) — read in place from
// PETSc's storage, not copied, with the scatter that brings the ghost values
// of a distributed vector: what the processor-block smoothers sweep over.
//
// The arrays are checked out of PETSc (MatGetRowIJ, MatSeqAIJGetArrayRead of
// the SeqAIJ blocks: the matrix's own storage) for this object's lifetime, so
// they follow value changes of the matrix; refresh() fetches them again after
// anything that may have reallocated it.
#pragma once

#include <vector>

#include "parallel/petsc_handle.hh"

namespace cmg::parallel {

class LocalRows {
 public:
  /// Collective (creates the ghost scatter). A is lent and must outlive this.
  explicit LocalRows(Mat A);
  ~LocalRows();
  LocalRows(const LocalRows&) = delete;
  LocalRows& operator=(const LocalRows&) = delete;

  const PetscInt *start = nullptr, *column = nullptr;  ///< owned columns, local numbers
  const double* value = nullptr;
  const PetscInt *off_start = nullptr, *off_column = nullptr;  ///< other columns: index into the ghost vector
  const double* off_value = nullptr;
  int n_rows() const { return n_rows_; }
  int n_ghosts() const { return n_ghosts_; }

  /// The arrays again, after A's values changed (same pattern; not collective).
  void refresh();
  /// The ghost values of x (collective), readable until the next call.
  const double* ghosts(Vec x);
  /// The reverse: per ghost column a value (n_ghosts()), combined into its
  /// owner's entry of y by `mode` (ADD_VALUES, MAX_VALUES, MIN_VALUES).
  /// Collective.
  void combine_into_owners(const std::vector<double>& ghost_values, Vec y, InsertMode mode);

 private:
  void release();
  Mat A_;
  int n_rows_ = 0, n_ghosts_ = 0;
  Handle<Vec> ghost_;
  Handle<VecScatter> scatter_;
  const double* read_ = nullptr;
};

}  // namespace cmg::parallel
