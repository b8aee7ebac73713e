#include "solver/direct_solver.hh"

#include <Eigen/CholmodSupport>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "solver/timer.hh"

namespace cmg::solver {

namespace {

using CholMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

// Eigen's wrapper keeps the CHOLMOD factor protected; the pivot check needs it.
class Cholesky : public Eigen::CholmodDecomposition<CholMatrix, Eigen::Lower> {
 public:
  const cholmod_factor* factor() const { return m_cholmodFactor; }
  bool failed() { return cholmod().status < 0; }
};

}  // namespace

struct DirectSolver::Impl {
  Cholesky chol;
  CholMatrix M;  // A viewed in column-major order with 64-bit indices
  Vector diag;   // diagonal of A, for the pivot check
};

DirectSolver::DirectSolver(DirectSolverOptions options) : impl_(std::make_unique<Impl>()), options_(options) {}
DirectSolver::~DirectSolver() = default;
DirectSolver::DirectSolver(DirectSolver&&) noexcept = default;
DirectSolver& DirectSolver::operator=(DirectSolver&&) noexcept = default;

bool DirectSolver::analyze(const Matrix& A) {
  const auto t0 = std::chrono::steady_clock::now();
  ok_ = analyzed_ = false;
  error_.clear();
  if (A.rows() != A.cols() || !A.isCompressed()) {
    error_ = "DirectSolver: matrix must be square and compressed";
    return false;
  }
  n_ = static_cast<int>(A.rows());
  // The CSR arrays of a symmetric A are the CSC arrays of Aᵀ = A: copy with
  // wider indices, no transposition.
  CholMatrix& M = impl_->M;
  M.resize(n_, n_);
  M.resizeNonZeros(A.nonZeros());
  for (int i = 0; i <= n_; ++i) M.outerIndexPtr()[i] = A.outerIndexPtr()[i];
  for (long k = 0; k < A.nonZeros(); ++k) M.innerIndexPtr()[k] = A.innerIndexPtr()[k];
  std::copy(A.valuePtr(), A.valuePtr() + A.nonZeros(), M.valuePtr());
  impl_->chol.setMode(options_.mode == DirectSolverOptions::Mode::simplicial   ? Eigen::CholmodSimplicialLLt
                      : options_.mode == DirectSolverOptions::Mode::supernodal ? Eigen::CholmodSupernodalLLt
                                                                               : Eigen::CholmodAuto);
  impl_->chol.cholmod().print = 0;  // failures are reported through error()
  impl_->chol.analyzePattern(M);
  analyze_seconds_ = seconds_since(t0);
  if (impl_->chol.failed()) {
    error_ = "DirectSolver: CHOLMOD analysis failed (status " + std::to_string(impl_->chol.cholmod().status) +
             ", out of memory?)";
    return false;
  }
  analyzed_ = true;
  return true;
}

bool DirectSolver::factorize(const Matrix& A) {
  const auto t0 = std::chrono::steady_clock::now();
  ok_ = false;
  error_.clear();
  if (!analyzed_) {
    error_ = "DirectSolver: factorize() before a successful analyze()";
    return false;
  }
  if (A.rows() != n_ || A.nonZeros() != impl_->M.nonZeros()) {
    error_ = "DirectSolver: matrix pattern differs from the analysed one";
    return false;
  }
  CholMatrix& M = impl_->M;
  std::copy(A.valuePtr(), A.valuePtr() + A.nonZeros(), M.valuePtr());
  impl_->diag = A.diagonal();
  impl_->chol.factorize(M);
  factorize_seconds_ = seconds_since(t0);
  const cholmod_factor* L = impl_->chol.factor();
  if (impl_->chol.failed() && impl_->chol.cholmod().status != CHOLMOD_NOT_POSDEF) {
    error_ = "DirectSolver: CHOLMOD factorisation failed (status " + std::to_string(impl_->chol.cholmod().status) +
             ", out of memory?)";
    return false;
  }
  if (impl_->chol.info() != Eigen::Success) {
    error_ = "DirectSolver: matrix is not positive definite (CHOLMOD stopped at column " +
             std::to_string(static_cast<long>(L->minor)) + " of " + std::to_string(n_) + ")";
    return false;
  }
  // Relative pivot check: d_k = L_kk² (LLᵀ) against the diagonal of A.
  const auto* perm = static_cast<const SuiteSparse_long*>(L->Perm);
  const auto* x = static_cast<const double*>(L->x);
  double worst = INFINITY;
  long worst_row = -1;
  auto check = [&](long k, double lkk) {
    const double d = L->is_ll ? lkk * lkk : lkk;
    const long row = perm ? perm[k] : k;
    const double ratio = d / std::abs(impl_->diag[row]);
    if (!(ratio >= worst)) {  // also catches NaN
      worst = ratio;
      worst_row = row;
    }
  };
  if (L->is_super) {
    const auto* super = static_cast<const SuiteSparse_long*>(L->super);
    const auto* pi = static_cast<const SuiteSparse_long*>(L->pi);
    const auto* px = static_cast<const SuiteSparse_long*>(L->px);
    for (size_t s = 0; s < L->nsuper; ++s) {
      const long ncols = super[s + 1] - super[s], nrows = pi[s + 1] - pi[s];
      for (long j = 0; j < ncols; ++j) check(super[s] + j, x[px[s] + j * nrows + j]);
    }
  } else {
    const auto* p = static_cast<const SuiteSparse_long*>(L->p);
    for (long k = 0; k < n_; ++k) check(k, x[p[k]]);
  }
  if (worst < 0.0) {  // an LDLᵀ factor (simplicial, chosen automatically) goes on past negative pivots
    error_ = "DirectSolver: matrix is not positive definite (negative pivot at row " + std::to_string(worst_row) +
             " of " + std::to_string(n_) + ")";
    return false;
  }
  if (!(worst >= options_.singular_tolerance)) {
    error_ = "DirectSolver: matrix is numerically singular (relative pivot " + std::to_string(worst) + " at row " +
             std::to_string(worst_row) + ", tolerance " + std::to_string(options_.singular_tolerance) + ")";
    return false;
  }
  ok_ = true;
  return true;
}

void DirectSolver::solve(const Vector& b, Vector& x) const {
  if (!ok_) throw std::logic_error("DirectSolver::solve without a successful factorisation: " + error_);
  x = impl_->chol.solve(b);
}

}  // namespace cmg::solver
