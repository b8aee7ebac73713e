#include "solver/monotone_multigrid.hh"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "solver/operator.hh"

namespace cmg::solver {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

bool weights_monotone(const Matrix& P) {
  for (int j = 0; j < P.rows(); ++j) {
    double sum = 0.0;
    for (int k = P.outerIndexPtr()[j]; k < P.outerIndexPtr()[j + 1]; ++k) {
      const double v = P.valuePtr()[k];
      if (v < 0.0 || v > 1.0) return false;
      sum += v;
    }
    if (sum > 1.0 + 1e-12) return false;
  }
  return true;
}

}  // namespace

TruncatedMonotoneMultigrid::TruncatedMonotoneMultigrid(const BoxConstrainedProblem& problem,
                                                       std::vector<Matrix> prolongations,
                                                       MonotoneMultigridOptions options)
    : problem_(problem),
      options_(options),
      h_(problem.matrix(), problem.fixed(), std::move(prolongations), problem.block_size(), options.coarse_solver),
      D_(problem.matrix(), problem.block_size()) {
  const int L = h_.finest();
  monotone_.assign(L + 1, 0);
  row_abs_sum_.resize(L + 1);
  for (int l = 1; l <= L; ++l) {
    const Matrix& P = h_.prolongation(l);
    const bool ok = weights_monotone(P);
    if (options.restriction == ObstacleRestriction::monotone && !ok)
      throw std::invalid_argument("TruncatedMonotoneMultigrid: prolongation P_" + std::to_string(l) +
                                  " has weights outside [0, 1] (or row sums > 1); the monotone "
                                  "obstacle restriction is invalid, use conservative/automatic");
    monotone_[l] = options.restriction == ObstacleRestriction::conservative ? 0 : ok;
    if (!monotone_[l]) {
      auto& s = row_abs_sum_[l];
      s.assign(P.rows(), 0.0);
      for (int j = 0; j < P.rows(); ++j)
        for (int k = P.outerIndexPtr()[j]; k < P.outerIndexPtr()[j + 1]; ++k) s[j] += std::abs(P.valuePtr()[k]);
    }
  }
  for (auto* v : {&w_, &f_, &r_, &lo_, &hi_, &lo_tmp_, &hi_tmp_}) v->resize(L + 1);
  for (int l = 0; l <= L; ++l) {
    const long n = h_.matrix(l).rows();
    for (auto* v : {&w_, &f_, &r_, &lo_, &hi_, &lo_tmp_, &hi_tmp_}) (*v)[l] = Vector::Zero(n);
  }
  frozen_.assign(problem.size(), 0);
}

void TruncatedMonotoneMultigrid::set_diagonal(BlockDiagonal D) {
  if (D.block_size() != problem_.block_size() || D.size() != problem_.size())
    throw std::invalid_argument("TruncatedMonotoneMultigrid::set_diagonal: " + std::to_string(D.n_blocks()) +
                                " blocks of size " + std::to_string(D.block_size()) + " for a problem of " +
                                std::to_string(problem_.size()) + " dofs in blocks of " +
                                std::to_string(problem_.block_size()));
  D_ = std::move(D);
}

void TruncatedMonotoneMultigrid::smooth(int l, const Vector& f, Vector& w, const Vector& lo, const Vector& hi,
                                        int sweeps) {
  for (int s = 0; s < sweeps; ++s)
    projected_block_gauss_seidel_sweep(h_.block_size(), h_.matrix(l), f, w, h_.diagonal(l), lo, hi, options_.smoother);
}

void TruncatedMonotoneMultigrid::restrict_obstacles(int l, const Vector& lo, const Vector& hi, Vector& lo_c,
                                                    Vector& hi_c) const {
  const Matrix& R = h_.restriction(l);
  const char* mask = h_.mask(l).data();
  const int nc = static_cast<int>(R.rows());
  const int* o = R.outerIndexPtr();
  const int* c = R.innerIndexPtr();
  const double* v = R.valuePtr();
  for (int I = 0; I < nc; ++I) {
    double a = -inf, b = inf;
    if (monotone_[l]) {
      for (int k = o[I]; k < o[I + 1]; ++k) {
        const int j = c[k];
        if (mask[j] || v[k] == 0.0) continue;
        a = std::max(a, lo[j]);
        b = std::min(b, hi[j]);
      }
    } else {
      double rho = inf;
      for (int k = o[I]; k < o[I + 1]; ++k) {
        const int j = c[k];
        if (mask[j] || v[k] == 0.0) continue;
        rho = std::min(rho, std::max(0.0, std::min(-lo[j], hi[j])) / row_abs_sum_[l][j]);
      }
      a = -rho;
      b = rho;
    }
    lo_c[I] = a;
    hi_c[I] = b;
  }
}

void TruncatedMonotoneMultigrid::coarse_correction(int l) {
  Vector& w = w_[l];
  const Vector& f = f_[l];
  const Vector& lo = lo_[l];
  const Vector& hi = hi_[l];
  w.setZero();
  if (l == 0) {
    h_.coarse_correct(f, w);  // w = A_0⁻¹ f
    double t = 1.0;
    for (long I = 0; I < w.size(); ++I) {
      if (w[I] > hi[I])
        t = std::min(t, hi[I] / w[I]);
      else if (w[I] < lo[I])
        t = std::min(t, lo[I] / w[I]);
    }
    if (t < 1.0) {
      ++cutbacks_;
      w *= std::max(t, 0.0);
      for (long I = 0; I < w.size(); ++I) w[I] = std::clamp(w[I], lo[I], hi[I]);
      smooth(0, f, w, lo, hi, options_.coarse_sweeps);
    }
    return;
  }
  smooth(l, f, w, lo, hi, options_.pre_smoothing);
  multiply(h_.matrix(l), w, r_[l]);
  r_[l] = f - r_[l];
  lo_tmp_[l] = lo - w;
  hi_tmp_[l] = hi - w;
  h_.restrict_vector(l, r_[l], f_[l - 1]);
  restrict_obstacles(l, lo_tmp_[l], hi_tmp_[l], lo_[l - 1], hi_[l - 1]);
  coarse_correction(l - 1);
  h_.prolongate_add(l, w_[l - 1], w);
  for (long i = 0; i < w.size(); ++i) w[i] = std::clamp(w[i], lo[i], hi[i]);  // round-off only
  smooth(l, f, w, lo, hi, options_.post_smoothing);
}

void TruncatedMonotoneMultigrid::iterate(Vector& x) {
  const BoxConstrainedProblem& p = problem_;
  const int L = h_.finest();
  const int bs = p.block_size();
  for (int s = 0; s < options_.pre_smoothing; ++s)
    projected_block_gauss_seidel_sweep(bs, p.matrix(), p.rhs(), x, D_, p.lower(), p.upper(), options_.smoother);
  if (L > 0) {
    p.active_set(x, frozen_);
    h_.set_truncation(frozen_, options_.truncation_update);
    p.residual(x, r_[L]);
    lo_tmp_[L] = p.lower() - x;
    hi_tmp_[L] = p.upper() - x;
    h_.restrict_vector(L, r_[L], f_[L - 1]);
    restrict_obstacles(L, lo_tmp_[L], hi_tmp_[L], lo_[L - 1], hi_[L - 1]);
    coarse_correction(L - 1);
    h_.prolongate_add(L, w_[L - 1], x);
    p.project(x);  // round-off only
  }
  for (int s = 0; s < options_.post_smoothing; ++s)
    projected_block_gauss_seidel_sweep(bs, p.matrix(), p.rhs(), x, D_, p.lower(), p.upper(), options_.smoother);
}

}  // namespace cmg::solver
