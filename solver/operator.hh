// The small operator abstraction that lets matrices, smoothers, multigrid and
// CG plug into each other (after MFEM's Operator / Solver).
#pragma once

#include "solver/types.hh"

namespace cmg::solver {

/// y = A x for a square linear operator.
class LinearOperator {
 public:
  virtual ~LinearOperator() = default;
  virtual void apply(const Vector& x, Vector& y) const = 0;
  virtual int rows() const = 0;
};

/// z ≈ A⁻¹ r, computed from z = 0. Not const: preconditioners keep work
/// vectors. Symmetric preconditioners (for CG) say so in their documentation.
class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  virtual void apply(const Vector& r, Vector& z) = 0;
};

/// y = A x with direct CSR access (no temporaries). y is resized if needed.
void multiply(const Matrix& A, const Vector& x, Vector& y);

/// A Matrix as a LinearOperator. The matrix is lent and must outlive the operator.
class MatrixOperator : public LinearOperator {
 public:
  explicit MatrixOperator(const Matrix& A) : A_(A) {}
  explicit MatrixOperator(Matrix&&) = delete;  // would dangle
  void apply(const Vector& x, Vector& y) const override { multiply(A_, x, y); }
  int rows() const override { return static_cast<int>(A_.rows()); }
  const Matrix& matrix() const { return A_; }

 private:
  const Matrix& A_;
};

/// The truncated matrix without forming it: on unmasked rows A applied to v
/// with its masked entries zeroed (the columns of masked dofs removed),
/// identity on masked rows. A Krylov method started from a vector that is
/// zero on the masked dofs, with a right-hand side zero there, keeps it zero:
/// this is A_II in disguise (the inner systems of TNNMG and of the
/// active-set method). Both arguments are lent; the mask may change between
/// applications.
class TruncatedOperator : public LinearOperator {
 public:
  TruncatedOperator(const Matrix& A, const DofMask& masked) : A_(A), masked_(masked) {}
  TruncatedOperator(Matrix&&, const DofMask&) = delete;  // would dangle
  TruncatedOperator(const Matrix&, DofMask&&) = delete;
  void apply(const Vector& v, Vector& y) const override;
  int rows() const override { return static_cast<int>(A_.rows()); }

 private:
  const Matrix& A_;
  const DofMask& masked_;
  mutable Vector w_;
};

}  // namespace cmg::solver
