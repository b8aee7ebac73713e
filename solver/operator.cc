#include "solver/operator.hh"

#include <cassert>

#include "solver/sweep_kernel.hh"

namespace cmg::solver {

void multiply(const Matrix& A, const Vector& x, Vector& y) {
  assert(A.isCompressed() && x.size() == A.cols());
  const int n = static_cast<int>(A.rows());
  if (y.size() != n) y.resize(n);
  const double* xp = x.data();
  double* yp = y.data();
  const kernel::Csr csr(A);
  // Consecutive rows with one column list (the dofs of a node, node-major)
  // are multiplied in one pass; the groups are found from the pattern, so
  // any matrix works. After a failed attempt the next rows go one by one:
  // in a scalar matrix, rows of equal length and end columns are common and
  // trying each made the 2D membrane matvec 35 % slower.
  constexpr int rows_before_retry = 32;
  int single = 0;  // rows to take one by one before trying to group again
  for (int i = 0; i < n;) {
    if (single == 0) {
      if (i + 3 <= n && kernel::share_columns(csr, i, 3)) {
        kernel::shared_rows_product<3>(csr, xp, i, yp + i);
        i += 3;
        continue;
      }
      if (i + 2 <= n && kernel::share_columns(csr, i, 2)) {
        kernel::shared_rows_product<2>(csr, xp, i, yp + i);
        i += 2;
        continue;
      }
      single = rows_before_retry;
    }
    yp[i] = kernel::row_product(csr, xp, i);
    ++i;
    --single;
  }
}

void TruncatedOperator::apply(const Vector& v, Vector& y) const {
  w_ = v;
  for (long i = 0; i < v.size(); ++i)
    if (masked_[i]) w_[i] = 0.0;
  multiply(A_, w_, y);
  for (long i = 0; i < v.size(); ++i)
    if (masked_[i]) y[i] = v[i];
}

}  // namespace cmg::solver
