// The discrete problem every contact solver of ContactMG works on (DESIGN.md
// "The discrete problem"):
//
//     minimise J(x) = ½ xᵀ A x − bᵀ x   subject to  lo ≤ x ≤ hi,
//
// A symmetric positive definite, node-major blocks of size d, bounds ±inf
// where unconstrained, lo = hi for fixed (Dirichlet) dofs. Kornhuber 1994;
// Gräser & Kornhuber 2009.
#pragma once

#include "solver/types.hh"

namespace cmg::solver {

/// Ownership: A is lent (must outlive the problem and every solver built on
/// it); b and the bounds are owned copies. Throws std::invalid_argument on
/// inconsistent sizes, lo > hi, NaN bounds or a block size that does not
/// divide the size.
class BoxConstrainedProblem {
 public:
  BoxConstrainedProblem(const Matrix& A, Vector b, Vector lower, Vector upper, int block_size = 1);
  /// A temporary matrix would dangle: lend one that outlives the problem.
  BoxConstrainedProblem(Matrix&&, Vector, Vector, Vector, int = 1) = delete;

  const Matrix& matrix() const { return A_; }
  const Vector& rhs() const { return b_; }
  const Vector& lower() const { return lo_; }
  const Vector& upper() const { return hi_; }
  int block_size() const { return bs_; }
  int size() const { return static_cast<int>(b_.size()); }

  double energy(const Vector& x) const;
  /// r = b − A x.
  void residual(const Vector& x, Vector& r) const;
  /// Componentwise projection onto [lo, hi].
  void project(Vector& x) const;
  /// Largest bound violation of x (0 if feasible).
  double infeasibility(const Vector& x) const;

  /// Dofs with lo = hi: never changed by any solver.
  const DofMask& fixed() const { return fixed_; }
  /// Non-fixed dofs of x sitting exactly on a bound (the active set).
  void active_set(const Vector& x, DofMask& active) const;
  long count_active(const Vector& x) const;

 private:
  const Matrix& A_;
  Vector b_, lo_, hi_;
  int bs_;
  DofMask fixed_;
};

}  // namespace cmg::solver
