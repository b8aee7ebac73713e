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

/// Whether rows row+1 .. row+count−1 may share the column list of row
/// `row`: as many entries, the same first and last column (a cheap filter;
/// shared_rows_product checks the rest).
inline bool may_share_columns(const Csr& A, int row, int count) {
  const int begin = A.outer[row], len = A.outer[row + 1] - begin;
  if (len == 0) return false;
  for (int a = 1; a < count; ++a) {
    const int other = A.outer[row + a];
    if (A.outer[row + a + 1] - other != len || A.inner[other] != A.inner[begin] ||
        A.inner[other + len - 1] != A.inner[begin + len - 1])
      return false;
  }
  return true;
}

/// s[a] = Σ_k A(row+a, k) x_k for G rows of equal length, in one pass over
/// row's columns, each x_k gathered once for all G rows; false (s undefined)
/// if the rows' column lists differ after all. The rows of one node of a
/// node-major elasticity matrix share their columns (unless Dirichlet rows
/// were replaced by identity rows); one pass makes 3D elasticity's matvec
/// and sweeps 20–25 % faster than G passes. The check runs inside the same
/// loop: a separate comparison first costs as much as it saves (measured,
/// tet4 cube at 823,875 dofs).
template <int G>
inline bool shared_rows_product(const Csr& A, const double* x, int row, double* s) {
  const int begin = A.outer[row], len = A.outer[row + 1] - begin;
  const int* col = A.inner + begin;
  const int* other[G];
  const double* v[G];
  for (int a = 0; a < G; ++a) {
    other[a] = A.inner + A.outer[row + a];
    v[a] = A.value + A.outer[row + a];
    s[a] = 0.0;
  }
  int differ = 0;
  for (int k = 0; k < len; ++k) {
    const int c = col[k];
    const double xk = x[c];
    for (int a = 1; a < G; ++a) differ |= other[a][k] ^ c;
    for (int a = 0; a < G; ++a) s[a] += v[a][k] * xk;
  }
  return differ == 0;
}

/// Residual of block i (dofs BS·i .. BS·i+BS−1) into r[0..BS).
template <int BS>
inline void block_residual(const Csr& A, const double* b, const double* x, int i, double* r) {
  if (BS > 1 && may_share_columns(A, BS * i, BS) && shared_rows_product<BS>(A, x, BS * i, r)) {
    for (int a = 0; a < BS; ++a) r[a] = b[BS * i + a] - r[a];
    return;
  }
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
