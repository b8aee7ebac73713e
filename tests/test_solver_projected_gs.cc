// Projected block Gauss-Seidel: exact local box solves (against brute force),
// monotone energy, feasibility, convergence to the constrained minimiser.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "solver/box_loop.hh"
#include "solver/projected_gauss_seidel.hh"
#include "test_solver_obstacle.hh"

namespace cmg::solver {
namespace {

using namespace testing;

// Reference: projected coordinate descent to convergence (exact for SPD).
template <int BS>
void brute_force(const Eigen::Matrix<double, BS, BS>& D, const double* r, const double* lo, const double* hi,
                 double* x) {
  Eigen::Matrix<double, BS, 1> d = Eigen::Matrix<double, BS, 1>::Zero();
  for (int it = 0; it < 20000; ++it)
    for (int a = 0; a < BS; ++a) {
      if (lo[a] == hi[a]) continue;
      const double g = r[a] - (D.row(a) * d)(0) + D(a, a) * d(a);
      d(a) = std::clamp(g / D(a, a), lo[a] - x[a], hi[a] - x[a]);
    }
  for (int a = 0; a < BS; ++a) x[a] += d(a);
}

template <int BS>
double local_energy(const Eigen::Matrix<double, BS, BS>& D, const double* r, const double* x0, const double* x) {
  Eigen::Matrix<double, BS, 1> d;
  for (int a = 0; a < BS; ++a) d(a) = x[a] - x0[a];
  Eigen::Matrix<double, BS, 1> rv = Eigen::Map<const Eigen::Matrix<double, BS, 1>>(r);
  return 0.5 * d.dot(D * d) - rv.dot(d);
}

template <int BS>
void check_local_solves(int n_cases) {
  const Vector rnd = random_vector(n_cases * (BS * BS + 4 * BS), 17 + BS);
  int k = 0;
  auto next = [&]() { return rnd[k++]; };
  int violated_cases = 0;
  for (int c = 0; c < n_cases; ++c) {
    Eigen::Matrix<double, BS, BS> G;
    for (int i = 0; i < BS; ++i)
      for (int j = 0; j < BS; ++j) G(i, j) = next();
    const Eigen::Matrix<double, BS, BS> D = G * G.transpose() + 0.2 * Eigen::Matrix<double, BS, BS>::Identity();
    double r[BS], lo[BS], hi[BS], x[BS], y[BS];
    for (int a = 0; a < BS; ++a) {
      r[a] = 2.0 * next();
      x[a] = 0.3 * next();
      const double u = next(), v = next();
      // Mix of unbounded, one-sided, two-sided and fixed components.
      const int kind = (c + a) % 5;
      lo[a] = kind == 0 ? -kInf : x[a] - std::abs(u) * 0.5;
      hi[a] = kind == 1 ? kInf : x[a] + std::abs(v) * 0.5;
      if (kind == 4 && c % 3 == 0) lo[a] = hi[a] = x[a];
    }
    std::copy(x, x + BS, y);
    double x0[BS];
    std::copy(x, x + BS, x0);
    solve_local_box<BS>(D.data(), r, lo, hi, x);  // D symmetric: row/column major agree
    brute_force<BS>(D, r, lo, hi, y);
    for (int a = 0; a < BS; ++a) {
      ASSERT_GE(x[a], lo[a]) << "case " << c;
      ASSERT_LE(x[a], hi[a]) << "case " << c;
      EXPECT_NEAR(x[a], y[a], 1e-9) << "case " << c << " comp " << a;
      if (lo[a] == hi[a]) {
        EXPECT_EQ(x[a], x0[a]);
      }
    }
    EXPECT_LE(local_energy<BS>(D, r, x0, x), local_energy<BS>(D, r, x0, y) + 1e-12);
    bool on_bound = false;
    for (int a = 0; a < BS; ++a) on_bound |= lo[a] < hi[a] && (x[a] == lo[a] || x[a] == hi[a]);
    violated_cases += on_bound;
  }
  EXPECT_GT(violated_cases, n_cases / 5);  // the constraints matter in many cases
}

TEST(ProjectedGaussSeidel, LocalBoxSolveIsExact) {
  check_local_solves<1>(200);
  check_local_solves<2>(300);
  check_local_solves<3>(300);
}

TEST(ProjectedGaussSeidel, MonotoneFeasibleAndConvergentOnObstacleProblem) {
  const auto t = obstacle_problem(3, 3);  // 17x17 nodes
  const BoxConstrainedProblem p = t.problem();
  ProjectedBlockGaussSeidel gs(p, {1, SweepDirection::symmetric});
  Vector x = Vector::Zero(p.size());
  BoxLoopOptions o;
  o.loop.max_iterations = 3000;
  o.loop.tolerance = 1e-13;
  const BoxSolveResult res = solve_box_loop(gs, p, x, o);
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_EQ(res.energy_increases, 0);
  for (size_t k = 1; k < res.history.size(); ++k)
    EXPECT_LE(res.history[k].energy, res.history[k - 1].energy + 1e-13 * std::abs(res.history[k].energy));
  EXPECT_EQ(p.infeasibility(x), 0.0);
  EXPECT_GT(res.history.back().active, 10);
  EXPECT_EQ(res.history.back().active_changes, 0);
  // KKT: residual ≤ 0 on the lower-active set (force pushes down onto ψ), = 0 elsewhere.
  Vector r;
  p.residual(x, r);
  for (int i = 0; i < p.size(); ++i) {
    if (p.fixed()[i]) continue;
    if (x[i] == p.lower()[i]) {
      EXPECT_LE(r[i], 1e-8);
    } else {
      EXPECT_NEAR(r[i], 0.0, 1e-8);
    }
  }
}

TEST(ProjectedGaussSeidel, BlockVersionOnContactAndTrustRegionBoxes) {
  for (double tr : {0.0, 0.02}) {
    const auto t = contact_problem(2, 3, 2, 0.1, tr);
    const BoxConstrainedProblem p = t.problem();
    ProjectedBlockGaussSeidel gs(p, {2, SweepDirection::forward});
    Vector x = Vector::Zero(p.size());
    BoxLoopOptions o;
    o.loop.max_iterations = 200;
    o.loop.tolerance = 1e-6;
    const BoxSolveResult res = solve_box_loop(gs, p, x, o);
    EXPECT_EQ(res.energy_increases, 0) << tr;
    EXPECT_EQ(p.infeasibility(x), 0.0);
    EXPECT_GT(res.history.back().active, 0);
    EXPECT_LT(res.history.back().energy, res.history.front().energy);
    for (int i = 0; i < p.size(); ++i) {
      if (p.fixed()[i]) {
        ASSERT_EQ(x[i], p.lower()[i]);
      }
    }
  }
}

TEST(ProjectedGaussSeidel, InvalidProblemsThrow) {
  const auto t = obstacle_problem(3, 1);
  Vector lo = t.lo, hi = t.hi;
  hi[7] = 0.0;
  lo[7] = 1.0;
  EXPECT_THROW(BoxConstrainedProblem(t.A, t.b, lo, hi), std::invalid_argument);
  EXPECT_THROW(BoxConstrainedProblem(t.A, t.b, t.lo, t.hi, 2), std::invalid_argument);
  EXPECT_THROW(BoxConstrainedProblem(t.A, t.b.head(3), t.lo, t.hi), std::invalid_argument);
}

}  // namespace
}  // namespace cmg::solver
