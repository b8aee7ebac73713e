#include "solver/box_problem.hh"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/operator.hh"

namespace cmg::solver {

BoxConstrainedProblem::BoxConstrainedProblem(const Matrix& A, Vector b, Vector lower, Vector upper, int block_size)
    : A_(A), b_(std::move(b)), lo_(std::move(lower)), hi_(std::move(upper)), bs_(block_size) {
  const long n = A.rows();
  if (A.cols() != n || b_.size() != n || lo_.size() != n || hi_.size() != n)
    throw std::invalid_argument("BoxConstrainedProblem: A is " + std::to_string(A.rows()) + "x" +
                                std::to_string(A.cols()) + ", b/lower/upper have " + std::to_string(b_.size()) + "/" +
                                std::to_string(lo_.size()) + "/" + std::to_string(hi_.size()) + " entries");
  if (block_size < 1 || block_size > 3 || n % block_size != 0)
    throw std::invalid_argument("BoxConstrainedProblem: block size " + std::to_string(block_size) +
                                " must be 1..3 and divide " + std::to_string(n));
  if (!A.isCompressed()) throw std::invalid_argument("BoxConstrainedProblem: A must be compressed");
  fixed_.assign(n, 0);
  for (long i = 0; i < n; ++i) {
    if (std::isnan(lo_[i]) || std::isnan(hi_[i]) || lo_[i] > hi_[i])
      throw std::invalid_argument("BoxConstrainedProblem: invalid bounds at dof " + std::to_string(i) + ": [" +
                                  std::to_string(lo_[i]) + ", " + std::to_string(hi_[i]) + "]");
    fixed_[i] = lo_[i] == hi_[i];
  }
}

double BoxConstrainedProblem::energy(const Vector& x) const {
  Vector Ax;
  multiply(A_, x, Ax);
  return 0.5 * x.dot(Ax) - b_.dot(x);
}

void BoxConstrainedProblem::residual(const Vector& x, Vector& r) const {
  multiply(A_, x, r);
  r = b_ - r;
}

void BoxConstrainedProblem::project(Vector& x) const {
  for (long i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], lo_[i], hi_[i]);
}

double BoxConstrainedProblem::infeasibility(const Vector& x) const {
  double v = 0.0;
  for (long i = 0; i < x.size(); ++i) v = std::max({v, lo_[i] - x[i], x[i] - hi_[i]});
  return v;
}

void BoxConstrainedProblem::active_set(const Vector& x, DofMask& active) const {
  active.assign(x.size(), 0);
  for (long i = 0; i < x.size(); ++i) active[i] = !fixed_[i] && (x[i] == lo_[i] || x[i] == hi_[i]);
}

long BoxConstrainedProblem::count_active(const Vector& x) const {
  long n = 0;
  for (long i = 0; i < x.size(); ++i) n += !fixed_[i] && (x[i] == lo_[i] || x[i] == hi_[i]);
  return n;
}

}  // namespace cmg::solver
