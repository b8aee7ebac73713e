// Row kernels shared by the linear and the projected block Gauss-Seidel
// sweeps (internal to solver/). Direct CSR access: the residual of one block
// is computed in a single pass over its rows, without Eigen temporaries.
#pragma once

#include "solver/types.hh"

namespace cmg::solver::kernel {

/// Raw CSR view of a row-major matrix (the matrix must be compressed).
struct Csr {
  const int* outer;
  const int* inner;
  const double* value;
  explicit Csr(const Matrix& A) : outer(A.outerIndexPtr()), inner(A.innerIndexPtr()), value(A.valuePtr()) {}
};

/// r = b_i − Σ_j A_ij x_j for dof row `row` (all columns, diagonal included).
inline double row_residual(const Csr& A, const double* b, const double* x, int row) {
  double s = b[row];
  for (int k = A.outer[row]; k < A.outer[row + 1]; ++k) s -= A.value[k] * x[A.inner[k]];
  return s;
}

/// Residual of block i (dofs BS·i .. BS·i+BS−1) into r[0..BS).
template <int BS>
inline void block_residual(const Csr& A, const double* b, const double* x, int i, double* r) {
  for (int a = 0; a < BS; ++a) r[a] = row_residual(A, b, x, BS * i + a);
}

/// r ← D r for a BS×BS row-major block D, written into y.
template <int BS>
inline void block_apply(const double* D, const double* r, double* y) {
  for (int a = 0; a < BS; ++a) {
    double s = 0.0;
    for (int c = 0; c < BS; ++c) s += D[a * BS + c] * r[c];
    y[a] = s;
  }
}

}  // namespace cmg::solver::kernel
