// Row kernels shared by the linear and the projected block Gauss-Seidel
// sweeps (internal to solver/). Direct CSR access: the residual of one block
// is computed in a single pass over its rows, without Eigen temporaries.
#pragma once

#include <algorithm>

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

/// Rows longer than this are multiplied one by one: grouping the 81-entry
/// rows of hex8 elasticity made its matvec 20 % slower, while the 45-entry
/// rows of tet4 elasticity gain 15–20 % (tet4 and hex8 cubes at 823,875 dofs;
/// more concurrent streams than the prefetcher follows, presumably).
inline constexpr int max_shared_row_length = 64;

/// Whether rows row+1 .. row+count−1 have the column list of row `row`.
/// The rows of one node of a node-major elasticity matrix do (they couple to
/// the same nodes), unless Dirichlet rows were replaced by identity rows.
/// Lengths and end columns first, so that the rows of a scalar matrix are
/// turned down after a few comparisons.
inline bool share_columns(const Csr& A, int row, int count) {
  const int begin = A.outer[row], len = A.outer[row + 1] - begin;
  if (len == 0 || len > max_shared_row_length) return false;
  for (int a = 1; a < count; ++a) {
    const int other = A.outer[row + a];
    if (A.outer[row + a + 1] - other != len || A.inner[other] != A.inner[begin] ||
        A.inner[other + len - 1] != A.inner[begin + len - 1])
      return false;
  }
  for (int a = 1; a < count; ++a)
    if (!std::equal(A.inner + begin, A.inner + begin + len, A.inner + A.outer[row + a])) return false;
  return true;
}

/// s[a] = Σ_k A(row+a, k) x_k for G rows that share row's column list
/// (share_columns): one pass over the columns, each x_k gathered once for
/// all G rows: 3D tet4 elasticity's matvec and sweeps 15–20 % faster than G
/// passes (tet4 cube, 823,875 dofs).
template <int G>
inline void shared_rows_product(const Csr& A, const double* x, int row, double* s) {
  const int begin = A.outer[row], len = A.outer[row + 1] - begin;
  const int* col = A.inner + begin;
  const double* v[G];
  for (int a = 0; a < G; ++a) {
    v[a] = A.value + A.outer[row + a];
    s[a] = 0.0;
  }
  for (int k = 0; k < len; ++k) {
    const double xk = x[col[k]];
    for (int a = 0; a < G; ++a) s[a] += v[a][k] * xk;
  }
}

/// Residual of block i (dofs BS·i .. BS·i+BS−1) into r[0..BS).
template <int BS>
inline void block_residual(const Csr& A, const double* b, const double* x, int i, double* r) {
  if (BS > 1 && share_columns(A, BS * i, BS)) {
    shared_rows_product<BS>(A, x, BS * i, r);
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
