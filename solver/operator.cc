#include "solver/operator.hh"

#include <cassert>

namespace cmg::solver {

void multiply(const Matrix& A, const Vector& x, Vector& y) {
  assert(A.isCompressed() && x.size() == A.cols());
  const int n = static_cast<int>(A.rows());
  if (y.size() != n) y.resize(n);
  const int* o = A.outerIndexPtr();
  const int* c = A.innerIndexPtr();
  const double* v = A.valuePtr();
  const double* xp = x.data();
  double* yp = y.data();
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int k = o[i]; k < o[i + 1]; ++k) s += v[k] * xp[c[k]];
    yp[i] = s;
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
