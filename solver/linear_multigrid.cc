#include "solver/linear_multigrid.hh"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cmg::solver {

namespace {

GalerkinHierarchy make_hierarchy(const Matrix& A, DofMask fixed, std::vector<Matrix> P, const MultigridOptions& o) {
  if (o.pre_smoothing < 0 || o.post_smoothing < 0 || o.cycle_gamma < 1)
    throw std::invalid_argument("LinearMultigrid: smoothing steps must be >= 0 and cycle_gamma >= 1");
  return GalerkinHierarchy(A, std::move(fixed), std::move(P), o.block_size, o.coarse_solver, o.algebraic);
}

}  // namespace

LinearMultigrid::LinearMultigrid(const Matrix& A, DofMask fixed, std::vector<Matrix> prolongations,
                                 MultigridOptions options)
    : options_(options), h_(make_hierarchy(A, std::move(fixed), std::move(prolongations), options)) {
  const int levels = h_.n_levels();
  x_.resize(levels);
  b_.resize(levels);
  r_.resize(levels);
  // The cycle on level l works on the caller's x and b (finest) or on
  // x_[l], b_[l] (coarser), and keeps its residual in r_[l] (l ≥ 1): no
  // finest-level copies of x and b, no coarsest residual.
  for (int l = 0; l < levels; ++l) {
    const long n = h_.matrix(l).rows();
    if (l < levels - 1) {
      x_[l] = Vector::Zero(n);
      b_[l] = Vector::Zero(n);
    }
    if (l > 0) r_[l] = Vector::Zero(n);
  }
}

void LinearMultigrid::smooth(int l, const Vector& b, Vector& x, int sweeps, SweepDirection dir) {
  const DofMask* mask = l == h_.finest() ? &h_.mask(l) : nullptr;
  for (int s = 0; s < sweeps; ++s)
    block_gauss_seidel_sweep(h_.block_size(), h_.matrix(l), b, x, h_.diagonal(l), mask, dir);
}

void LinearMultigrid::level_cycle(int l, const Vector& b, Vector& x) {
  if (l == 0) {
    h_.coarse_correct(b, x);
    return;
  }
  const bool symmetric = options_.smoother == SweepDirection::symmetric;
  const SweepDirection pre = symmetric ? SweepDirection::forward : options_.smoother;
  const SweepDirection post = symmetric ? SweepDirection::backward : options_.smoother;
  smooth(l, b, x, options_.pre_smoothing, pre);
  Vector& r = r_[l];
  multiply(h_.matrix(l), x, r);
  r = b - r;
  h_.restrict_vector(l, r, b_[l - 1]);
  x_[l - 1].setZero();
  // The algebraic levels stand in for the exact solve on the coarsest mesh
  // level: that level is cycled twice. Graded 3D hemisphere, 16,200 coarse
  // and 123,693 fine dofs, TNNMG: rate 0.245 with one cycle there, 0.107
  // with two, 0.082 with the exact solve (at 1/6 of its truncation cost).
  const int k = h_.algebraic_levels();
  const int gamma = (k > 0 && l - 1 == k) ? std::max(2, options_.cycle_gamma) : options_.cycle_gamma;
  for (int g = 0; g < gamma; ++g) level_cycle(l - 1, b_[l - 1], x_[l - 1]);
  h_.prolongate_add(l, x_[l - 1], x);
  smooth(l, b, x, options_.post_smoothing, post);
}

void LinearMultigrid::cycle(const Vector& b, Vector& x) {
  const long n = h_.matrix(h_.finest()).rows();
  if (b.size() != n || x.size() != n)
    throw std::invalid_argument("LinearMultigrid::cycle: vectors of size " + std::to_string(b.size()) + "/" +
                                std::to_string(x.size()) + ", matrix of size " + std::to_string(n));
  level_cycle(h_.finest(), b, x);
}

void LinearMultigrid::apply(const Vector& r, Vector& z) {
  z.setZero(r.size());
  cycle(r, z);
}

}  // namespace cmg::solver
