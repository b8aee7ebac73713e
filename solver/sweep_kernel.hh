// Row kernels shared by the linear and the projected block Gauss-Seidel
// sweeps, serial (solver/) and processor-block (parallel/, on a rank's own
// rows). Direct CSR access: the residual of one block is computed in a single
// pass over its rows, without Eigen temporaries.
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
  Csr(const int* outer_index, const int* inner_index, const double* values)
      : outer(outer_index), inner(inner_index), value(values) {}
};

/// Σ_j A_ij x_j for dof row `row`. A long row is summed in four partial
/// sums: one sum is a chain of dependent additions (the compiler may not
/// reorder them), and the 81 entries of a hex8 elasticity row then cost
/// the chain's latency, not the bandwidth. Measured on the hex8 cube at
/// 823,875 dofs (rows one at a time, breadth-first numbering): matvec
/// 52.5 ms with one sum, 44.1 ms with four (18 GB/s, the triad rate).
inline double row_product(const Csr& A, const double* x, int row) {
  const int begin = A.outer[row], end = A.outer[row + 1];
  if (end - begin < 16) {
    double s = 0.0;
    for (int k = begin; k < end; ++k) s += A.value[k] * x[A.inner[k]];
    return s;
  }
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  int k = begin;
  for (; k + 4 <= end; k += 4) {
    s0 += A.value[k] * x[A.inner[k]];
    s1 += A.value[k + 1] * x[A.inner[k + 1]];
    s2 += A.value[k + 2] * x[A.inner[k + 2]];
    s3 += A.value[k + 3] * x[A.inner[k + 3]];
  }
  for (; k < end; ++k) s0 += A.value[k] * x[A.inner[k]];
  return (s0 + s1) + (s2 + s3);
}

/// r = b_i − Σ_j A_ij x_j for dof row `row` (all columns, diagonal included).
inline double row_residual(const Csr& A, const double* b, const double* x, int row) {
  return b[row] - row_product(A, x, row);
}

/// The same residual for a Gauß–Seidel sweep, with the entries the sweep
/// has just updated subtracted last: in a forward sweep the columns below
/// the row in ascending order (so x_{row−1} comes last), in a backward one
/// those above it in descending order. In a numbering that keeps
/// neighbours close (grid/node_ordering.hh) the previous row is a
/// neighbour, and a sum that needs its new value early waits for it: the
/// sweep then runs at the latency of one row after another instead of the
/// bandwidth. Measured on the scalar 2D membrane matrix at 1.4e6 dofs,
/// breadth-first: forward sweep 17.5 ms in column order, 11.8–12.1 ms so
/// (refinement numbering, column order: 14.5 ms). Columns sorted.
template <bool Forward>
inline double sweep_row_residual(const Csr& A, const double* b, const double* x, int row) {
  const int begin = A.outer[row], end = A.outer[row + 1];
  int split = begin;  // the first column >= row
  while (split < end && A.inner[split] < row) ++split;
  double s = b[row];
  if (Forward) {
    for (int k = split; k < end; ++k) s -= A.value[k] * x[A.inner[k]];
    for (int k = begin; k < split; ++k) s -= A.value[k] * x[A.inner[k]];
  } else {
    for (int k = begin; k < split; ++k) s -= A.value[k] * x[A.inner[k]];
    for (int k = end - 1; k >= split; --k) s -= A.value[k] * x[A.inner[k]];
  }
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

/// Residual of block i (dofs BS·i .. BS·i+BS−1) into r[0..BS), for a sweep
/// in the given direction (scalar rows: sweep_row_residual; the blocks of
/// 2 or 3 rows carry enough independent work per row to hide the wait).
template <int BS>
inline void block_residual(const Csr& A, const double* b, const double* x, int i, double* r, bool forward) {
  if (BS == 1) {
    r[0] = forward ? sweep_row_residual<true>(A, b, x, i) : sweep_row_residual<false>(A, b, x, i);
    return;
  }
  if (share_columns(A, BS * i, BS)) {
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
