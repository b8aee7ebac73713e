// A rank's rows of a MATMPIAIJ matrix, copied into plain CSR arrays (the
// columns of owned dofs numbered locally, the others by their place in the
// ghost vector), with the scatter that brings the ghost values of a
// distributed vector: what the processor-block smoothers sweep over.
#pragma once

#include <vector>

#include "parallel/petsc_handle.hh"

namespace cmg::parallel {

struct LocalRows {
  /// Collective (creates the ghost scatter).
  explicit LocalRows(Mat A);
  ~LocalRows();
  LocalRows(const LocalRows&) = delete;
  LocalRows& operator=(const LocalRows&) = delete;

  std::vector<PetscInt> start, column;  ///< owned columns, local numbers
  std::vector<double> value;
  std::vector<PetscInt> off_start, off_column;  ///< other columns: index into the ghost vector
  std::vector<double> off_value;
  int n_rows() const { return static_cast<int>(start.size()) - 1; }

  /// A's values again (same pattern as at construction; not collective).
  void refresh(Mat A);
  /// The ghost values of x (collective), readable until the next call.
  const double* ghosts(Vec x);

 private:
  Handle<Vec> ghost_;
  Handle<VecScatter> scatter_;
  const double* read_ = nullptr;
};

}  // namespace cmg::parallel
