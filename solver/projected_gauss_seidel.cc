#include "solver/projected_gauss_seidel.hh"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "solver/detail/small_dense.hh"
#include "solver/sweep_kernel.hh"

namespace cmg::solver {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// The moving components of one block, in correction form: minimise
// ½ dᵀ M d − rᵀ d over dl ≤ d ≤ du (m ≤ 3 components, M SPD).
struct LocalProblem {
  int m = 0;
  double M[9], r[3], dl[3], du[3];
  bool bounded[3];

  double energy(const double* d) const {
    double e = 0.0;
    for (int p = 0; p < m; ++p) {
      double s = 0.0;
      for (int q = 0; q < m; ++q) s += M[p * m + q] * d[q];
      e += d[p] * (0.5 * s - r[p]);
    }
    return e;
  }

  // Solves for the components with status 0, the others held at their bound.
  bool solve_free(const int* status, double* d) const {
    int F[3], nf = 0;
    for (int p = 0; p < m; ++p) {
      if (status[p] == 0)
        F[nf++] = p;
      else
        d[p] = status[p] < 0 ? dl[p] : du[p];
    }
    if (nf == 0) return true;
    double Mf[9] = {}, rf[3] = {}, df[3];
    for (int s = 0; s < nf; ++s) {
      rf[s] = r[F[s]];
      for (int p = 0; p < m; ++p)
        if (status[p] != 0) rf[s] -= M[F[s] * m + p] * d[p];
      for (int t = 0; t < nf; ++t) Mf[s * nf + t] = M[F[s] * m + F[t]];
    }
    if (!small_dense::solve_spd(nf, Mf, rf, df)) return false;
    for (int s = 0; s < nf; ++s) d[F[s]] = df[s];
    return true;
  }

  // All free/lower/upper patterns of the bounded components; each solution is
  // clamped into the box (a feasible candidate) and the least energy wins.
  // The true minimiser is the solution of its own pattern, so it is found.
  void enumerate(double* d, int* status) const {
    int bpos[3], nb = 0;
    for (int p = 0; p < m; ++p)
      if (bounded[p]) bpos[nb++] = p;
    int n_patterns = 1;
    for (int k = 0; k < nb; ++k) n_patterns *= 3;
    double best = inf;
    for (int code = 0; code < n_patterns; ++code) {
      int st[3] = {0, 0, 0};
      bool valid = true;
      for (int k = 0, c = code; k < nb; ++k, c /= 3) {
        const int choice = c % 3 - 1;  // −1 lower, 0 free, +1 upper
        const int p = bpos[k];
        if ((choice < 0 && dl[p] == -inf) || (choice > 0 && du[p] == inf)) valid = false;
        st[p] = choice;
      }
      double cand[3];
      if (!valid || !solve_free(st, cand)) continue;
      for (int p = 0; p < m; ++p) {
        if (st[p] != 0 || !bounded[p]) continue;
        if (cand[p] <= dl[p]) {
          cand[p] = dl[p];
          st[p] = -1;
        } else if (cand[p] >= du[p]) {
          cand[p] = du[p];
          st[p] = 1;
        }
      }
      const double e = energy(cand);
      if (e < best) {
        best = e;
        std::copy(cand, cand + m, d);
        std::copy(st, st + m, status);
      }
    }
  }
};

}  // namespace

template <int BS>
void solve_local_box(const double* D, const double* r, const double* lo, const double* hi, double* x) {
  if constexpr (BS == 1) {
    // What the general path below computes for one dof, without its
    // bookkeeping: the clamped minimiser of the parabola (a scalar projected
    // sweep with every dof bounded: 24-27 ms against 40-41 ms at 1.4e6 dofs).
    if (!(lo[0] < hi[0] && D[0] > 0.0)) return;
    double d;
    if (!small_dense::solve_spd(1, D, r, &d)) return;
    x[0] = d < lo[0] - x[0] ? lo[0] : d > hi[0] - x[0] ? hi[0] : std::clamp(x[0] + d, lo[0], hi[0]);
    return;
  }
  int idx[BS];
  LocalProblem lp;
  int nb = 0, the_bounded = -1;
  for (int a = 0; a < BS; ++a)
    if (lo[a] < hi[a] && D[a * BS + a] > 0.0) idx[lp.m++] = a;
  const int m = lp.m;
  if (m == 0) return;
  for (int p = 0; p < m; ++p) {
    const int a = idx[p];
    lp.r[p] = r[a];
    lp.dl[p] = lo[a] - x[a];
    lp.du[p] = hi[a] - x[a];
    lp.bounded[p] = lo[a] > -inf || hi[a] < inf;
    if (lp.bounded[p]) {
      ++nb;
      the_bounded = p;
    }
    for (int q = 0; q < m; ++q) lp.M[p * m + q] = D[a * BS + idx[q]];
  }
  double d[3];
  int status[3] = {0, 0, 0};
  if (!lp.solve_free(status, d)) return;  // not SPD: leave the block alone
  bool violated = false;
  for (int p = 0; p < m; ++p)
    if (lp.bounded[p] && (d[p] < lp.dl[p] || d[p] > lp.du[p])) violated = true;
  if (violated) {
    if (nb == 1) {
      // One interval constraint: the reduced energy in that component is a
      // convex parabola, so clamping its unconstrained minimiser is exact.
      const int p = the_bounded;
      status[p] = d[p] < lp.dl[p] ? -1 : 1;
      lp.solve_free(status, d);
    } else {
      lp.enumerate(d, status);
    }
  }
  for (int p = 0; p < m; ++p) {
    const int a = idx[p];
    if (status[p] < 0)
      x[a] = lo[a];
    else if (status[p] > 0)
      x[a] = hi[a];
    else
      x[a] = std::clamp(x[a] + d[p], lo[a], hi[a]);  // rounding only
  }
}

template void solve_local_box<1>(const double*, const double*, const double*, const double*, double*);
template void solve_local_box<2>(const double*, const double*, const double*, const double*, double*);
template void solve_local_box<3>(const double*, const double*, const double*, const double*, double*);

namespace {

template <int BS>
void projected_pass(const kernel::Csr& A, const double* b, double* x, int n_blocks, const BlockDiagonal& D,
                    const double* lo, const double* hi, bool forward) {
  double r[BS], dx[BS];
  if constexpr (BS == 1) {
    // The scalar case as solve_local_box<1> computes it, with the stored
    // inverse for the division and the square root of its 1 × 1 Cholesky
    // factor: Gauß–Seidel is a chain from one row to the next, and those
    // two latencies sat on it (a bounded scalar pass at 4.2e6 dofs: 103 ms
    // against 44 ms for the linear sweep).
    const double* inv = D.inverse(0);
    for (int s = 0; s < n_blocks; ++s) {
      const int i = forward ? s : n_blocks - 1 - s;
      const double l = lo[i], h = hi[i], a = inv[i];
      if (!(l < h) || !(a > 0.0)) continue;
      kernel::block_residual<1>(A, b, x, i, r, forward);
      const double d = r[0] * a;
      x[i] = d < l - x[i] ? l : d > h - x[i] ? h : std::clamp(x[i] + d, l, h);
    }
    return;
  }
  for (int s = 0; s < n_blocks; ++s) {
    const int i = forward ? s : n_blocks - 1 - s;
    const int row0 = BS * i;
    bool unbounded = true, all_fixed = true;
    for (int a = 0; a < BS; ++a) {
      const double l = lo[row0 + a], h = hi[row0 + a];
      if (l != -inf || h != inf) unbounded = false;
      if (l != h) all_fixed = false;
    }
    if (all_fixed) continue;
    kernel::block_residual<BS>(A, b, x, i, r, forward);
    if (unbounded) {
      kernel::block_apply<BS>(D.inverse(i), r, dx);
      for (int a = 0; a < BS; ++a) x[row0 + a] += dx[a];
    } else {
      solve_local_box<BS>(D.block(i), r, lo + row0, hi + row0, x + row0);
    }
  }
}

}  // namespace

template <int BS>
void projected_block_gauss_seidel_sweep(const Matrix& A, const Vector& b, Vector& x, const BlockDiagonal& D,
                                        const Vector& lower, const Vector& upper, SweepDirection dir) {
  const kernel::Csr csr(A);
  const int nb = static_cast<int>(A.rows() / BS);
  if (dir != SweepDirection::backward)
    projected_pass<BS>(csr, b.data(), x.data(), nb, D, lower.data(), upper.data(), true);
  if (dir != SweepDirection::forward)
    projected_pass<BS>(csr, b.data(), x.data(), nb, D, lower.data(), upper.data(), false);
}

template void projected_block_gauss_seidel_sweep<1>(const Matrix&, const Vector&, Vector&, const BlockDiagonal&,
                                                    const Vector&, const Vector&, SweepDirection);
template void projected_block_gauss_seidel_sweep<2>(const Matrix&, const Vector&, Vector&, const BlockDiagonal&,
                                                    const Vector&, const Vector&, SweepDirection);
template void projected_block_gauss_seidel_sweep<3>(const Matrix&, const Vector&, Vector&, const BlockDiagonal&,
                                                    const Vector&, const Vector&, SweepDirection);

void projected_block_gauss_seidel_sweep(int block_size, const Matrix& A, const Vector& b, Vector& x,
                                        const BlockDiagonal& D, const Vector& lower, const Vector& upper,
                                        SweepDirection dir) {
  switch (block_size) {
    case 1:
      return projected_block_gauss_seidel_sweep<1>(A, b, x, D, lower, upper, dir);
    case 2:
      return projected_block_gauss_seidel_sweep<2>(A, b, x, D, lower, upper, dir);
    case 3:
      return projected_block_gauss_seidel_sweep<3>(A, b, x, D, lower, upper, dir);
  }
  throw std::invalid_argument("projected_block_gauss_seidel_sweep: block size must be 1, 2 or 3, got " +
                              std::to_string(block_size));
}

ProjectedBlockGaussSeidel::ProjectedBlockGaussSeidel(const BoxConstrainedProblem& problem,
                                                     ProjectedGaussSeidelOptions options)
    : problem_(problem), options_(options), D_(problem.matrix(), problem.block_size()) {}

void ProjectedBlockGaussSeidel::iterate(Vector& x) {
  for (int s = 0; s < options_.sweeps; ++s)
    projected_block_gauss_seidel_sweep(problem_.block_size(), problem_.matrix(), problem_.rhs(), x, D_,
                                       problem_.lower(), problem_.upper(), options_.direction);
}

void ProjectedBlockGaussSeidel::set_diagonal(BlockDiagonal D) {
  if (D.block_size() != problem_.block_size() || D.size() != problem_.size())
    throw std::invalid_argument("ProjectedBlockGaussSeidel::set_diagonal: size mismatch");
  D_ = std::move(D);
}

}  // namespace cmg::solver
