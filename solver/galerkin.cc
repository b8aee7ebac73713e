#include "solver/galerkin.hh"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cmg::solver {

Matrix galerkin_product(const Matrix& P, const Matrix& A) {
  GalerkinProduct g(P, A);
  Matrix C;
  C.swap(g.result());  // no copy
  return C;
}

GalerkinProduct::GalerkinProduct(const Matrix& P, const Matrix& A, const DofMask* row_mask)
    : GalerkinProduct(Matrix(P), A, row_mask) {}

void GalerkinProduct::swap(GalerkinProduct& other) noexcept {
  P_.swap(other.P_);
  R_.swap(other.R_);
  C_.swap(other.C_);
  std::swap(a_rows_, other.a_rows_);
  std::swap(a_nnz_, other.a_nnz_);
  std::swap(mask_, other.mask_);
  w_.swap(other.w_);
  mark_.swap(other.mark_);
  touched_.swap(other.touched_);
  acc_.swap(other.acc_);
  std::swap(stamp_, other.stamp_);
}

GalerkinProduct::GalerkinProduct(Matrix&& P, const Matrix& A, const DofMask* row_mask) {
  P_.swap(P);
  if (A.rows() != A.cols() || P_.rows() != A.rows())
    throw std::invalid_argument("GalerkinProduct: A is " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) +
                                ", P is " + std::to_string(P_.rows()) + "x" + std::to_string(P_.cols()));
  if (!A.isCompressed()) throw std::invalid_argument("GalerkinProduct: A must be compressed (call makeCompressed)");
  P_.makeCompressed();
  R_ = P_.transpose();  // storage-order-changing copy: CSR of Pᵀ
  R_.makeCompressed();
  const auto nf = static_cast<size_t>(P_.rows()), nc = static_cast<size_t>(P_.cols());
  w_.assign(nf, 0.0);
  mark_.assign(nf, 0u);
  acc_.assign(nc, 0.0);
  touched_.reserve(256);
  set_row_mask(row_mask);
  symbolic_and_numeric(A);
  a_rows_ = A.rows();
  a_nnz_ = A.nonZeros();
}

unsigned GalerkinProduct::next_stamp() {
  if (++stamp_ == 0) {  // wrapped around: markers of old rows could collide
    std::fill(mark_.begin(), mark_.end(), 0u);
    stamp_ = 1;
  }
  return stamp_;
}

// The pattern and the values in one pass (one traversal of R, A and P
// instead of two). The pattern comes from the structural nonzeros only, so
// that it stays valid when the row mask changes later; the values honour
// the mask.
void GalerkinProduct::symbolic_and_numeric(const Matrix& A) {
  const int nc = static_cast<int>(P_.cols());
  const int *ro = R_.outerIndexPtr(), *ri = R_.innerIndexPtr();
  const double* rv = R_.valuePtr();
  const int *ao = A.outerIndexPtr(), *ai = A.innerIndexPtr();
  const double* av = A.valuePtr();
  const int *po = P_.outerIndexPtr(), *pi = P_.innerIndexPtr();
  const double* pv = P_.valuePtr();
  const char* mask = mask_ ? mask_->data() : nullptr;
  double* w = w_.data();
  double* acc = acc_.data();
  std::vector<unsigned> cmark(nc, 0u);  // coarse marker, stamped like mark_
  std::vector<int> outer(nc + 1, 0);
  std::vector<int> cols;
  std::vector<double> vals;
  const size_t guess = static_cast<size_t>(A.nonZeros() / std::max<long>(1, A.rows())) * nc * 2;
  cols.reserve(guess);
  vals.reserve(guess);
  for (int I = 0; I < nc; ++I) {
    const unsigned s = next_stamp();
    touched_.clear();
    for (int q = ro[I]; q < ro[I + 1]; ++q) {
      const int k = ri[q];
      const double r = (mask && mask[k]) ? 0.0 : rv[q];
      for (int t = ao[k]; t < ao[k + 1]; ++t) {
        const int j = ai[t];
        if (mark_[j] != s) {
          mark_[j] = s;
          w[j] = r * av[t];
          touched_.push_back(j);
        } else {
          w[j] += r * av[t];
        }
      }
    }
    const size_t begin = cols.size();
    cols.push_back(I);  // the diagonal is always in the pattern (dead coarse dofs get a 1 there)
    cmark[I] = s;
    for (int j : touched_) {
      const double wj = (mask && mask[j]) ? 0.0 : w[j];
      for (int p = po[j]; p < po[j + 1]; ++p) {
        const int J = pi[p];
        if (cmark[J] != s) {
          cmark[J] = s;
          cols.push_back(J);
        }
        acc[J] += wj * pv[p];
      }
    }
    std::sort(cols.begin() + static_cast<long>(begin), cols.end());
    for (size_t p = begin; p < cols.size(); ++p) {
      vals.push_back(acc[cols[p]]);
      acc[cols[p]] = 0.0;
    }
    outer[I + 1] = static_cast<int>(cols.size());
  }
  C_ = Matrix(nc, nc);
  C_.resizeNonZeros(static_cast<long>(cols.size()));
  std::copy(outer.begin(), outer.end(), C_.outerIndexPtr());
  std::copy(cols.begin(), cols.end(), C_.innerIndexPtr());
  std::copy(vals.begin(), vals.end(), C_.valuePtr());
}

void GalerkinProduct::numeric_row(int I, const Matrix& A) {
  const int *ro = R_.outerIndexPtr(), *ri = R_.innerIndexPtr();
  const double* rv = R_.valuePtr();
  const int *ao = A.outerIndexPtr(), *ai = A.innerIndexPtr();
  const double* av = A.valuePtr();
  const int *po = P_.outerIndexPtr(), *pi = P_.innerIndexPtr();
  const double* pv = P_.valuePtr();
  const char* mask = mask_ ? mask_->data() : nullptr;
  double* w = w_.data();
  unsigned* mark = mark_.data();
  double* acc = acc_.data();

  // Stage 1: w = (Pᵀ)_I,: A, sparse over the fine dofs.
  const unsigned s = next_stamp();
  touched_.clear();
  for (int q = ro[I]; q < ro[I + 1]; ++q) {
    const int k = ri[q];
    if (mask && mask[k]) continue;
    const double r = rv[q];
    for (int t = ao[k]; t < ao[k + 1]; ++t) {
      const int j = ai[t];
      const double v = r * av[t];
      if (mark[j] != s) {
        mark[j] = s;
        w[j] = v;
        touched_.push_back(j);
      } else {
        w[j] += v;
      }
    }
  }
  // Stage 2: C_I,: = w P into the coarse accumulator.
  for (int j : touched_) {
    if (mask && mask[j]) continue;
    const double wj = w[j];
    for (int p = po[j]; p < po[j + 1]; ++p) acc[pi[p]] += wj * pv[p];
  }
  // Gather into the fixed pattern and leave the accumulator zero again.
  const int *co = C_.outerIndexPtr(), *ci = C_.innerIndexPtr();
  double* cv = C_.valuePtr();
  for (int p = co[I]; p < co[I + 1]; ++p) {
    cv[p] = acc[ci[p]];
    acc[ci[p]] = 0.0;
  }
}

void GalerkinProduct::check(const Matrix& A) const {
  if (A.rows() != a_rows_ || A.cols() != a_rows_ || A.nonZeros() != a_nnz_ || !A.isCompressed())
    throw std::invalid_argument(
        "GalerkinProduct::update: A must have the (compressed) pattern the product was built "
        "for: expected " +
        std::to_string(a_rows_) + " rows and " + std::to_string(a_nnz_) + " nonzeros, got " + std::to_string(A.rows()) +
        " rows and " + std::to_string(A.nonZeros()));
}

void GalerkinProduct::update(const Matrix& A) {
  check(A);
  const int nc = static_cast<int>(C_.rows());
  for (int I = 0; I < nc; ++I) numeric_row(I, A);
}

void GalerkinProduct::update_rows(const Matrix& A, std::span<const int> coarse_rows) {
  check(A);
  for (int I : coarse_rows) numeric_row(I, A);
}

void GalerkinProduct::set_row_mask(const DofMask* mask) {
  if (mask && static_cast<long>(mask->size()) != P_.rows())
    throw std::invalid_argument("GalerkinProduct::set_row_mask: mask has " + std::to_string(mask->size()) +
                                " entries, P has " + std::to_string(P_.rows()) + " rows");
  mask_ = mask;
}

}  // namespace cmg::solver
