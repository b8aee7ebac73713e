// A user's own obstacle problem, solved with ContactMG's TNNMG through the
// public headers of solver/ alone (no meshes, no ContactMG assembly).
//
// Problem: −Δu = f on (0,1)², u = 0 on the boundary, u ≤ ψ, with the
// 5-point finite-difference Laplacian on the interior nodes of a uniform
// grid with n = 2^k − 1 points per direction, and the bilinear
// prolongations between the nested grids built here by hand.
// Checks: TNNMG converges, its rate is small, and the KKT conditions hold.
#include <cmath>
#include <cstdio>
#include <vector>

#include "solver/box_loop.hh"
#include "solver/box_problem.hh"
#include "solver/tnnmg.hh"

using cmg::solver::Matrix;
using cmg::solver::Vector;

static Matrix laplacian(int n) {
  const double h = 1.0 / (n + 1);
  std::vector<Eigen::Triplet<double>> t;
  auto id = [n](int i, int j) { return i + n * j; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      t.emplace_back(id(i, j), id(i, j), 4.0 / (h * h));
      if (i > 0) t.emplace_back(id(i, j), id(i - 1, j), -1.0 / (h * h));
      if (i < n - 1) t.emplace_back(id(i, j), id(i + 1, j), -1.0 / (h * h));
      if (j > 0) t.emplace_back(id(i, j), id(i, j - 1), -1.0 / (h * h));
      if (j < n - 1) t.emplace_back(id(i, j), id(i, j + 1), -1.0 / (h * h));
    }
  Matrix A(n * n, n * n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

// Bilinear interpolation from the (nc x nc) interior grid to (2nc+1)^2.
static Matrix prolongation(int nc) {
  const int nf = 2 * nc + 1;
  std::vector<Eigen::Triplet<double>> t;
  auto w1 = [](int i, int nc, std::vector<std::pair<int, double>>& out) {
    out.clear();  // fine index i (0-based interior) -> coarse indices with weights
    if ((i + 1) % 2 == 0) {
      out.push_back({(i + 1) / 2 - 1, 1.0});
    } else {
      const int left = (i + 1) / 2 - 1, right = left + 1;
      if (left >= 0) out.push_back({left, 0.5});
      if (right < nc) out.push_back({right, 0.5});
    }
  };
  std::vector<std::pair<int, double>> wx, wy;
  for (int j = 0; j < nf; ++j)
    for (int i = 0; i < nf; ++i) {
      w1(i, nc, wx);
      w1(j, nc, wy);
      for (auto [ci, a] : wx)
        for (auto [cj, b] : wy) t.emplace_back(i + nf * j, ci + nc * cj, a * b);
    }
  Matrix P(nf * nf, nc * nc);
  P.setFromTriplets(t.begin(), t.end());
  return P;
}

int main() {
  const int levels = 6;
  int n = 1;
  std::vector<Matrix> P;
  for (int l = 1; l < levels; ++l) {
    P.push_back(prolongation(n));
    n = 2 * n + 1;
  }
  const Matrix A = laplacian(n);
  const double h = 1.0 / (n + 1);
  Vector b(n * n), lo(n * n), hi(n * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = (i + 1) * h, y = (j + 1) * h;
      b[i + n * j] = 20.0;  // load f
      lo[i + n * j] = -INFINITY;
      hi[i + n * j] = 0.05 + 0.2 * ((x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5));  // obstacle ψ
    }
  cmg::solver::BoxConstrainedProblem problem(A, b, lo, hi, 1);
  cmg::solver::TNNMG tnnmg(problem, P);
  cmg::solver::BoxLoopOptions options;
  options.loop.tolerance = 1e-10;
  options.loop.max_iterations = 50;
  Vector x = Vector::Zero(n * n);
  const auto result = cmg::solver::solve_box_loop(tnnmg, problem, x, options);
  std::printf("obstacle_fd: %d unknowns, %d iterations, rate %.3f, %s, active %ld, energy increases %ld\n", n * n,
              result.iterations, result.rate, result.converged ? "converged" : "NOT converged", problem.count_active(x),
              result.energy_increases);
  // KKT: r = b − A x ≥ 0 ... with u ≤ ψ: r ≥ 0 everywhere up to tolerance, r = 0 where inactive.
  Vector r;
  problem.residual(x, r);
  double kkt = 0;
  for (int k = 0; k < n * n; ++k) {
    const bool active = x[k] >= hi[k] - 1e-12;
    kkt = std::max(kkt, active ? std::max(0.0, -r[k]) : std::fabs(r[k]));
  }
  std::printf("obstacle_fd: KKT violation %.2e (relative to |b| %.2e)\n", kkt, b.lpNorm<Eigen::Infinity>());
  const bool ok = result.converged && result.rate < 0.3 && kkt < 1e-6 * b.lpNorm<Eigen::Infinity>() &&
                  result.energy_increases == 0 && problem.count_active(x) > 0;
  return ok ? 0 : 1;
}
