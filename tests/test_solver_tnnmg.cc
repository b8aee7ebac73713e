// TNNMG: monotone energy, feasibility, level-independent rates on the 2D
// obstacle problem, dirty-row truncation updates, block problems (contact,
// trust-region boxes), agreement with the KKT conditions, and its
// replaceable parts (an ℓ1-style dominating smoother diagonal, a user's
// linear correction).
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "solver/box_loop.hh"
#include "solver/cg.hh"
#include "solver/tnnmg.hh"
#include "test_solver_obstacle.hh"

namespace cmg::solver {
namespace {

using namespace testing;

Vector reference_solution(const BoxConstrainedProblem& p, std::vector<Matrix> P) {
  TNNMG tn(p, std::move(P));
  Vector x = Vector::Zero(p.size());
  BoxLoopOptions o;
  o.loop.max_iterations = 40;
  o.loop.tolerance = 1e-15;
  solve_box_loop(tn, p, x, o);
  return x;
}

void expect_monotone(const BoxSolveResult& r) {
  EXPECT_EQ(r.energy_increases, 0);
  for (size_t k = 1; k < r.history.size(); ++k)
    EXPECT_LE(r.history[k].energy, r.history[k - 1].energy + 1e-12 * std::abs(r.history[k - 1].energy))
        << "iteration " << k;
}

// KKT for min J on the box: r = b − Ax is ≤ 0 at the lower bound, ≥ 0 at the
// upper bound, 0 at free dofs.
void expect_kkt(const BoxConstrainedProblem& p, const Vector& x, double tol) {
  Vector r;
  p.residual(x, r);
  for (int i = 0; i < p.size(); ++i) {
    if (p.fixed()[i]) continue;
    if (x[i] == p.lower()[i]) {
      EXPECT_LE(r[i], tol) << i;
    } else if (x[i] == p.upper()[i]) {
      EXPECT_GE(r[i], -tol) << i;
    } else {
      EXPECT_NEAR(r[i], 0.0, tol) << i;
    }
  }
}

TnnmgOptions lean_options() {
  TnnmgOptions o;
  o.pre_smoothing = 1;
  o.smoother = SweepDirection::forward;
  o.linear.pre_smoothing = o.linear.post_smoothing = 1;
  return o;
}

TEST(Tnnmg, MonotoneFeasibleAndSolvesObstacleProblem) {
  for (bool two_sided : {false, true}) {
    const auto t = obstacle_problem(3, 5, -10.0, two_sided);
    const BoxConstrainedProblem p = t.problem();
    TNNMG tn(p, t.P);
    Vector x = Vector::Zero(p.size());
    BoxLoopOptions o;
    o.loop.tolerance = 1e-12;
    const BoxSolveResult r = solve_box_loop(tn, p, x, o);
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_LE(r.iterations, 15);
    expect_monotone(r);
    EXPECT_EQ(p.infeasibility(x), 0.0);
    EXPECT_GT(r.history.back().active, 100);
    EXPECT_EQ(r.history.back().active_changes, 0);
    expect_kkt(p, x, 1e-6 * p.rhs().cwiseAbs().maxCoeff());
    EXPECT_GE(tn.last_step().step, 0.0);
    long upper = 0, lower = 0;
    for (int i = 0; i < p.size(); ++i) {
      upper += !p.fixed()[i] && x[i] == p.upper()[i];
      lower += !p.fixed()[i] && x[i] == p.lower()[i];
    }
    EXPECT_GT(lower, 10);
    if (two_sided) {
      EXPECT_GT(upper, 10);
    }
  }
}

TEST(Tnnmg, RateIsSmallAndLevelIndependentOverFiveLevels) {
  for (int config = 0; config < 2; ++config) {
    std::vector<double> rates;
    for (int L = 3; L <= 7; ++L) {  // finest grids 17² ... 257²
      const auto t = obstacle_problem(3, L);
      const BoxConstrainedProblem p = t.problem();
      const Vector ref = reference_solution(p, t.P);
      TNNMG tn(p, t.P, config == 0 ? TnnmgOptions{} : lean_options());
      Vector x = Vector::Zero(p.size());
      BoxLoopOptions o;
      o.loop.tolerance = 1e-12;
      o.reference = &ref;
      const BoxSolveResult r = solve_box_loop(tn, p, x, o);
      EXPECT_TRUE(r.converged) << r.reason;
      expect_monotone(r);
      rates.push_back(r.error_rate);
      std::printf("TNNMG (%s) %3dx%-3d: %2d iterations, energy-error rate %.4f, %ld active\n",
                  config == 0 ? "default" : "lean   ", t.n, t.n, r.iterations, r.error_rate, r.history.back().active);
      EXPECT_LE(r.error_rate, 0.3);
      EXPECT_LE((x - ref).norm(), 1e-9 * ref.norm());
    }
    const auto [lo, hi] = std::minmax_element(rates.begin(), rates.end());
    EXPECT_LT(*hi - *lo, 0.1);
  }
}

TEST(Tnnmg, DirtyRowUpdatesGiveTheSameIteratesAsFullRecomputation) {
  const auto t = obstacle_problem(3, 6);
  const BoxConstrainedProblem p = t.problem();
  TnnmgOptions full = lean_options();
  full.truncation_update = TruncationUpdate::full;
  TNNMG a(p, t.P, lean_options()), b(p, t.P, full);
  Vector xa = Vector::Zero(p.size()), xb = xa;
  for (int k = 0; k < 8; ++k) {
    a.iterate(xa);
    b.iterate(xb);
    ASSERT_LE((xa - xb).norm(), 1e-11 * xb.norm()) << "iteration " << k;
  }
  const auto& ta = a.multigrid().timings();
  const auto& tb = b.multigrid().timings();
  std::printf("truncation updates: dirty rows %ld rows (%.4f s), full %ld rows (%.4f s)\n", ta.rows_recomputed,
              ta.truncation_seconds, tb.rows_recomputed, tb.truncation_seconds);
  EXPECT_LT(ta.rows_recomputed, tb.rows_recomputed / 4);
}

TEST(Tnnmg, ElasticContactBlockProblems) {
  for (int dim : {2, 3}) {
    for (double tr : {0.0, 0.03}) {
      const auto t = contact_problem(dim, 3, dim == 2 ? 4 : 2, 0.1, tr);
      const BoxConstrainedProblem p = t.problem();
      TNNMG tn(p, t.P);
      Vector x = Vector::Zero(p.size());
      BoxLoopOptions o;
      o.loop.tolerance = 1e-10;
      o.loop.max_iterations = 200;
      const BoxSolveResult r = solve_box_loop(tn, p, x, o);
      std::printf("TNNMG %dD contact%s: %d dofs, %d iterations, rate %.3f, %ld active\n", dim,
                  tr > 0 ? " + trust region" : "", p.size(), r.iterations, r.rate, r.history.back().active);
      EXPECT_TRUE(r.converged) << r.reason;
      expect_monotone(r);
      EXPECT_EQ(p.infeasibility(x), 0.0);
      EXPECT_GT(r.history.back().active, 0);
      expect_kkt(p, x, 1e-6);
      for (int i = 0; i < p.size(); ++i) {
        if (p.fixed()[i]) {
          ASSERT_EQ(x[i], p.lower()[i]);
        }
      }
    }
  }
}

// The loop's norm takes A x from the step (one product per iteration
// fewer): it must be A x of the iterate returned, to round-off, and absent
// when post-smoothing moved x after the line search.
TEST(Tnnmg, ProductOfTheIterateIsAx) {
  const auto t = contact_problem(3, 3, 2, 0.1, 0.0);
  const BoxConstrainedProblem p = t.problem();
  for (int post : {0, 1}) {
    TnnmgOptions options;
    options.post_smoothing = post;
    TNNMG tn(p, t.P, options);
    EXPECT_EQ(tn.product(), nullptr);  // before the first iteration
    Vector x = Vector::Zero(p.size());
    p.project(x);
    for (int k = 0; k < 4; ++k) {
      tn.iterate(x);
      if (post > 0) {
        EXPECT_EQ(tn.product(), nullptr);
        continue;
      }
      ASSERT_NE(tn.product(), nullptr);
      const Vector Ax = p.matrix() * x;
      EXPECT_LT((*tn.product() - Ax).lpNorm<Eigen::Infinity>(), 1e-13 * Ax.lpNorm<Eigen::Infinity>()) << k;
    }
  }
}

TEST(Tnnmg, UnconstrainedProblemIsLinearMultigrid) {
  auto t = obstacle_problem(3, 5);
  for (int i = 0; i < t.lo.size(); ++i)
    if (t.lo[i] != t.hi[i]) t.lo[i] = -kInf;
  const BoxConstrainedProblem p = t.problem();
  TNNMG tn(p, t.P, lean_options());
  Vector x = Vector::Zero(p.size());
  BoxLoopOptions o;
  o.loop.tolerance = 1e-10;
  const BoxSolveResult r = solve_box_loop(tn, p, x, o);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.history.back().active, 0);
  EXPECT_LE(r.rate, 0.2);
  EXPECT_LT((t.A * x - t.b).norm(), 1e-8 * t.b.norm());
}

TEST(Tnnmg, WithoutCoarseLevelsTheCorrectionIsAnExactTruncatedSolve) {
  // No prolongations: the "V-cycle" is a CHOLMOD solve of the truncated
  // problem, refactorised whenever the active set changes.
  const auto t = obstacle_problem(3, 3, -10.0, true);
  const BoxConstrainedProblem p = t.problem();
  TNNMG single(p, {}), multi(p, t.P);
  Vector xs = Vector::Zero(p.size()), xm = xs;
  BoxLoopOptions o;
  o.loop.tolerance = 1e-13;
  const BoxSolveResult rs = solve_box_loop(single, p, xs, o);
  const BoxSolveResult rm = solve_box_loop(multi, p, xm, o);
  EXPECT_TRUE(rs.converged) << rs.reason;
  EXPECT_EQ(rs.energy_increases, 0);
  EXPECT_LE(rs.iterations, rm.iterations);
  EXPECT_LE((xs - xm).norm(), 1e-9 * xm.norm());
}

TEST(Tnnmg, NanInTheDataStopsTheLoop) {
  auto t = obstacle_problem(3, 3);
  t.b[40] = std::nan("");
  const BoxConstrainedProblem p = t.problem();
  TNNMG tn(p, t.P);
  Vector x = Vector::Zero(p.size());
  const BoxSolveResult r = solve_box_loop(tn, p, x, {});
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.reason.find("NaN"), std::string::npos) << r.reason;
}

TEST(Tnnmg, DominatingL1DiagonalStaysMonotoneAndReachesTheSameSolution) {
  // The ℓ1 variant of a processor-block smoother (DESIGN.md "Room for what
  // comes next"), three "processes" in slabs: every block step with the
  // dominating diagonal still decreases J, so TNNMG stays monotone, and its
  // fixed points are those of the exact diagonal.
  for (int c = 0; c < 2; ++c) {
    const BoxTestProblem t = c == 0 ? obstacle_problem(3, 4, -10.0, true) : contact_problem(2, 3, 3);
    const BoxConstrainedProblem p = t.problem();
    const EnergyNorm norm(p.matrix());
    BoxLoopOptions o;
    o.loop.tolerance = 1e-12;
    o.loop.max_iterations = 200;
    TNNMG exact(p, t.P), l1(p, t.P);
    l1.set_diagonal(l1_diagonal(p.matrix(), p.block_size(), slab_owners(p.size() / p.block_size(), t.n, 3)));
    Vector x_exact = Vector::Zero(p.size()), x = x_exact;
    const BoxSolveResult re = solve_box_loop(exact, p, x_exact, o);
    const BoxSolveResult r = solve_box_loop(l1, p, x, o);
    std::printf("TNNMG %s: exact diagonal %d iterations, l1 diagonal %d iterations (rate %.3f)\n",
                c == 0 ? "obstacle" : "2D contact", re.iterations, r.iterations, r.rate);
    EXPECT_TRUE(r.converged) << r.reason;
    expect_monotone(r);
    EXPECT_EQ(p.infeasibility(x), 0.0);
    EXPECT_LE(norm(x - x_exact), 1e-8 * norm(x_exact));
    EXPECT_NE(r.history.front().energy, re.history.front().energy);  // the diagonal is the one set
  }
  const auto t = obstacle_problem(3, 3);
  const BoxConstrainedProblem p = t.problem();
  TNNMG tn(p, t.P);
  EXPECT_THROW(tn.set_diagonal(BlockDiagonal::from_blocks(std::vector<double>(9, 1.0), 1)), std::invalid_argument);
}

// A user's linear correction: unpreconditioned CG on the truncated matrix
// to a tight tolerance, an (almost) exact truncated Newton step.
class ExactTruncatedSolve : public LinearCorrection {
 public:
  explicit ExactTruncatedSolve(int& calls) : calls_(calls) {}
  void compute(const TruncatedLinearSystem& s, const Vector& r, Vector& c) override {
    ++calls_;
    for (long i = 0; i < r.size(); ++i) {
      if (s.masked[i]) {
        ASSERT_EQ(r[i], 0.0) << i;
      }
    }
    CgOptions cg;
    cg.max_iterations = 2000;
    cg.tolerance = 1e-13;
    pcg(s.matrix, r, c, nullptr, cg);
  }
  std::string name() const override { return "exact"; }

 private:
  int& calls_;
};

TEST(Tnnmg, LinearCorrectionIsAReplaceablePart) {
  const auto t = obstacle_problem(3, 4, -10.0, true);
  const BoxConstrainedProblem p = t.problem();
  BoxLoopOptions o;
  o.loop.tolerance = 1e-12;
  // The option chooses the built-in part; set by hand it gives the same iterates.
  TnnmgOptions with_pcg;
  with_pcg.linear_correction = TnnmgOptions::LinearCorrection::pcg;
  with_pcg.linear_cycles = 2;
  TNNMG by_option(p, t.P, with_pcg), by_part(p, t.P);
  EXPECT_EQ(by_option.linear_correction().name(), "pcg");
  EXPECT_EQ(by_part.linear_correction().name(), "cycles");
  by_part.set_linear_correction(std::make_unique<PcgCorrection>(2));
  Vector xo = Vector::Zero(p.size()), xp = xo;
  const BoxSolveResult ro = solve_box_loop(by_option, p, xo, o);
  const BoxSolveResult rp = solve_box_loop(by_part, p, xp, o);
  EXPECT_EQ(ro.iterations, rp.iterations);
  EXPECT_EQ(xo, xp);

  // A user-defined correction: monotone, the same solution, fewer iterations.
  TNNMG user(p, t.P);
  int calls = 0;
  user.set_linear_correction(std::make_unique<ExactTruncatedSolve>(calls));
  Vector x = Vector::Zero(p.size());
  const BoxSolveResult r = solve_box_loop(user, p, x, o);
  std::printf("TNNMG 33x33 two-sided: pcg(2) %d iterations, exact truncated solve %d\n", ro.iterations, r.iterations);
  EXPECT_TRUE(r.converged) << r.reason;
  expect_monotone(r);
  EXPECT_EQ(calls, r.iterations);
  EXPECT_LE(r.iterations, ro.iterations);
  EXPECT_LE((x - xo).norm(), 1e-9 * xo.norm());
  EXPECT_THROW(user.set_linear_correction(nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace cmg::solver
