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
  transpose_.swap(other.transpose_);
  pending_.swap(other.pending_);
  p_.swap(other.p_);
  in_p_.swap(other.in_p_);
  in_rows_.swap(other.in_rows_);
  in_y_.swap(other.in_y_);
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

// Rows of C are visited in increasing order, so the entries C_JI of row J
// are met in increasing column I: the next free slot of row J is C_JI's.
bool GalerkinProduct::build_transpose_positions() {
  const int nc = static_cast<int>(C_.rows());
  const int *co = C_.outerIndexPtr(), *ci = C_.innerIndexPtr();
  std::vector<int> next(co, co + nc);
  std::vector<int> t(static_cast<size_t>(C_.nonZeros()));
  for (int I = 0; I < nc; ++I)
    for (int q = co[I]; q < co[I + 1]; ++q) {
      const int J = ci[q];
      if (next[J] >= co[J + 1] || ci[next[J]] != I) return false;  // C_JI is not where symmetry puts it
      t[q] = next[J]++;
    }
  transpose_.swap(t);
  return true;
}

double GalerkinProduct::change_setup_entries() const {
  double entries = 0.0;
  if (transpose_.size() != static_cast<size_t>(C_.nonZeros())) entries += 2.0 * static_cast<double>(C_.nonZeros());
  if (pending_.size() != static_cast<size_t>(P_.rows())) entries += static_cast<double>(P_.rows());
  return entries;
}

bool GalerkinProduct::prepare_changes() {
  if (!mask_) throw std::logic_error("GalerkinProduct: mask changes need a row mask");
  if (transpose_.size() != static_cast<size_t>(C_.nonZeros()) && !build_transpose_positions()) return false;
  const auto nf = static_cast<size_t>(P_.rows()), nc = static_cast<size_t>(P_.cols());
  if (pending_.size() != nf) pending_.assign(nf, 0);
  if (p_.size() != nc) {
    p_.assign(nc, 0.0);
    in_p_.assign(nc, 0);
    in_rows_.assign(nc, 0);
    in_y_.assign(nc, 0);
  }
  return true;
}

// C += s (u vᵀ + v uᵀ + a u uᵀ), u in p_ (support u_support, marked in in_p_),
// v in acc_ (support v_support, marked in in_y_); both left zero. The rows K
// of supp(u) take every term; an entry C_JK with J outside supp(u) has only
// v_J u_K, added through its mirror C_KJ.
void GalerkinProduct::add_rank_two(double s, double a, const std::vector<int>& u_support,
                                   const std::vector<int>& v_support, std::vector<int>& rows, RankTwoChanges* applied) {
  const int *co = C_.outerIndexPtr(), *ci = C_.innerIndexPtr();
  double* cv = C_.valuePtr();
  const double* u = p_.data();
  double* v = acc_.data();
  for (int K : u_support) {
    const double uK = u[K], vK = v[K];
    for (int e = co[K]; e < co[K + 1]; ++e) {
      const int J = ci[e];
      const double uJ = u[J], vJ = v[J];
      cv[e] += s * (uK * vJ + vK * uJ + a * uK * uJ);
      if (!in_p_[J] && vJ != 0.0) cv[transpose_[e]] += s * vJ * uK;
    }
    if (!in_rows_[K]) {
      in_rows_[K] = 1;
      rows.push_back(K);
    }
  }
  if (applied) {
    applied->s.push_back(s);
    applied->a.push_back(a);
    for (int K : u_support) {
      applied->index.push_back(K);
      applied->value.push_back(u[K]);
    }
    applied->start.push_back(static_cast<int>(applied->index.size()));
    for (int J : v_support)
      if (v[J] != 0.0) {
        applied->index.push_back(J);
        applied->value.push_back(v[J]);
      }
    applied->start.push_back(static_cast<int>(applied->index.size()));
  }
  for (int J : v_support) {
    if (!in_rows_[J] && v[J] != 0.0) {
      in_rows_[J] = 1;
      rows.push_back(J);
    }
    v[J] = 0.0;
    in_y_[J] = 0;
  }
  for (int K : u_support) {
    p_[K] = 0.0;
    in_p_[K] = 0;
  }
}

bool GalerkinProduct::update_mask_changes(const Matrix& A, std::span<const int> changed, std::vector<int>& rows,
                                          RankTwoChanges* applied) {
  check(A);
  if (!prepare_changes()) return false;
  const char* mask = mask_->data();
  const int *ao = A.outerIndexPtr(), *ai = A.innerIndexPtr();
  const double* av = A.valuePtr();
  const int *po = P_.outerIndexPtr(), *pi = P_.innerIndexPtr();
  const double* pv = P_.valuePtr();
  double* y = acc_.data();  // the coarse accumulator, zero between rows
  const size_t first_row = rows.size();
  std::vector<int> u_support, y_support;
  for (int m : changed) pending_[m] = 1;
  for (int m : changed) {
    // P̂ as after the dofs before m and before the ones after it: k counts
    // as masked when its mask says so, unless its flip is still pending.
    pending_[m] = 0;
    double amm = 0.0;
    y_support.clear();
    for (int t = ao[m]; t < ao[m + 1]; ++t) {
      const int k = ai[t];
      if (k == m) {
        amm = av[t];
        continue;
      }
      if ((mask[k] != 0) != (pending_[k] != 0)) continue;
      for (int q = po[k]; q < po[k + 1]; ++q) {
        const int J = pi[q];
        if (!in_y_[J]) {
          in_y_[J] = 1;
          y_support.push_back(J);
        }
        y[J] += av[t] * pv[q];
      }
    }
    u_support.clear();
    for (int q = po[m]; q < po[m + 1]; ++q) {
      p_[pi[q]] = pv[q];
      in_p_[pi[q]] = 1;
      u_support.push_back(pi[q]);
    }
    add_rank_two(mask[m] ? -1.0 : 1.0, amm, u_support, y_support, rows, applied);
  }
  for (size_t i = first_row; i < rows.size(); ++i) in_rows_[rows[i]] = 0;
  return true;
}

bool GalerkinProduct::apply_changes(const RankTwoChanges& changes, std::span<const int> mask_changed,
                                    std::vector<int>& rows, RankTwoChanges* applied) {
  if (!prepare_changes()) return false;
  const char* mask = mask_->data();
  const int *po = P_.outerIndexPtr(), *pi = P_.innerIndexPtr();
  const double* pv = P_.valuePtr();
  const size_t first_row = rows.size();
  for (int m : mask_changed) pending_[m] = 1;
  std::vector<int> u_support, v_support;
  // w = P̂ᵀ x into the dense array w with marker `in`, support appended.
  auto restrict_into = [&](int begin, int end, double* w, char* in, std::vector<int>& support) {
    support.clear();
    for (int e = begin; e < end; ++e) {
      const int i = changes.index[e];
      if ((mask[i] != 0) != (pending_[i] != 0)) continue;  // masked before the flips
      const double x = changes.value[e];
      for (int q = po[i]; q < po[i + 1]; ++q) {
        const int J = pi[q];
        if (!in[J]) {
          in[J] = 1;
          support.push_back(J);
        }
        w[J] += x * pv[q];
      }
    }
  };
  for (int t = 0; t < changes.size(); ++t) {
    restrict_into(changes.start[2 * t], changes.start[2 * t + 1], p_.data(), in_p_.data(), u_support);
    restrict_into(changes.start[2 * t + 1], changes.start[2 * t + 2], acc_.data(), in_y_.data(), v_support);
    add_rank_two(changes.s[t], changes.a[t], u_support, v_support, rows, applied);
  }
  for (int m : mask_changed) pending_[m] = 0;
  for (size_t i = first_row; i < rows.size(); ++i) in_rows_[rows[i]] = 0;
  return true;
}

void GalerkinProduct::zero_row_and_column(int I) {
  if (transpose_.size() != static_cast<size_t>(C_.nonZeros()) && !build_transpose_positions())
    throw std::logic_error("GalerkinProduct::zero_row_and_column: the pattern of C is not symmetric");
  const int* co = C_.outerIndexPtr();
  double* cv = C_.valuePtr();
  for (int e = co[I]; e < co[I + 1]; ++e) {
    cv[transpose_[e]] = 0.0;
    cv[e] = 0.0;
  }
}

void GalerkinProduct::set_row_mask(const DofMask* mask) {
  if (mask && static_cast<long>(mask->size()) != P_.rows())
    throw std::invalid_argument("GalerkinProduct::set_row_mask: mask has " + std::to_string(mask->size()) +
                                " entries, P has " + std::to_string(P_.rows()) + " rows");
  mask_ = mask;
}

}  // namespace cmg::solver
