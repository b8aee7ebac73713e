// Sparse Cholesky (CHOLMOD through Eigen's CholmodSupport) for SPD matrices:
// the coarse-grid solver of the multigrid methods and, later, the inner
// solver of the primal-dual active-set method. CHOLMOD: Chen, Davis, Hager &
// Rajamanickam, Algorithm 887, ACM Trans. Math. Softw. 35 (2008).
#pragma once

#include <memory>
#include <string>

#include "solver/types.hh"

namespace cmg::solver {

struct DirectSolverOptions {
  /// A pivot d_k with d_k / A_kk below this counts as a failure: a floating
  /// body has a positive semidefinite matrix whose zero pivots come out of
  /// rounding with either sign, so CHOLMOD alone may not notice.
  double singular_tolerance = 1e-10;
  /// Supernodal (BLAS-3) or simplicial factorisation: CHOLMOD chooses from
  /// the analysis (supernodal when the flop count per factor entry is
  /// large, as for 3D elasticity of a few thousand dofs already) unless
  /// forced. A size threshold chose simplicial for a 16,200-dof 3D coarse
  /// matrix and made its factorisation 25 × slower.
  enum class Mode { automatic, simplicial, supernodal } mode = Mode::automatic;
  /// Read by the multigrid hierarchy, not by DirectSolver: an indefinite
  /// coarsest matrix is factorised with a diagonal shift A₀ + σ|diag A₀|
  /// (σ = 1e-6, 1e-5, ... 10, the first that works) instead of being an
  /// error. For nonconvex models (large-deformation Hessians), where the
  /// coarse correction only has to be a direction that TNNMG's line search
  /// checks; with it the fine model stays exact.
  bool shift_indefinite = false;
  /// Read by the multigrid hierarchy, not by DirectSolver: when the
  /// truncation of TNNMG, monotone multigrid or PDAS changes the coarsest
  /// matrix, its factor is not renewed at once. The coarse solves run CG
  /// preconditioned by the old factor, at most this many steps to a
  /// relative residual of stale_factor_tolerance, and only a solve that needs
  /// more renews the factor. 0: a new factor at every change. The coarse
  /// solve inside a cycle need not be exact: at 1e-2 TNNMG's rates on the
  /// resolved 3D Hertz mesh equal those with a fresh factor to three digits
  /// (one CG step, or 0.3, made them worse: 0.176 → 0.349, 0.188). It makes
  /// the cycle a slightly nonlinear map, so it is for cycles followed by a
  /// line search, not for preconditioners of CG.
  int stale_factor_steps = 0;
  double stale_factor_tolerance = 1e-2;
};

/// CHOLMOD LLᵀ of a symmetric positive definite matrix (64-bit indices, so
/// the size is limited by memory only). Only the symmetric values of A are
/// used: A must be symmetric (the lower triangle of the transpose is read).
///
/// analyze() orders and allocates for a pattern, factorize() computes the
/// numeric factor for a matrix with that pattern; both return false and set
/// error() on failure (not positive definite, numerically singular, out of
/// memory). solve() requires a successful factorisation.
class DirectSolver {
 public:
  explicit DirectSolver(DirectSolverOptions options = {});
  ~DirectSolver();
  DirectSolver(DirectSolver&&) noexcept;
  DirectSolver& operator=(DirectSolver&&) noexcept;

  bool analyze(const Matrix& A);
  bool factorize(const Matrix& A);
  bool compute(const Matrix& A) { return analyze(A) && factorize(A); }
  /// x = A⁻¹ b. Throws std::logic_error without a successful factorisation.
  void solve(const Vector& b, Vector& x) const;

  bool ok() const { return ok_; }
  const DirectSolverOptions& options() const { return options_; }
  const std::string& error() const { return error_; }
  int rows() const { return n_; }
  double analyze_seconds() const { return analyze_seconds_; }
  double factorize_seconds() const { return factorize_seconds_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DirectSolverOptions options_;
  int n_ = 0;
  bool analyzed_ = false, ok_ = false;
  std::string error_;
  double analyze_seconds_ = 0.0, factorize_seconds_ = 0.0;
};

}  // namespace cmg::solver
