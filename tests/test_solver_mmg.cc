// Kornhuber's truncated monotone multigrid: monotone energy, feasibility,
// obstacle restriction rules, and agreement of the three monotone methods
// (projected GS, TNNMG, MMG) on the same discrete problems, and an ℓ1-style
// dominating smoother diagonal.
#include <gtest/gtest.h>

#include <cstdio>

#include "solver/box_loop.hh"
#include "solver/monotone_multigrid.hh"
#include "solver/projected_gauss_seidel.hh"
#include "solver/tnnmg.hh"
#include "test_solver_obstacle.hh"

namespace cmg::solver {
namespace {

using namespace testing;

BoxSolveResult run(IterationStep& step, const BoxConstrainedProblem& p, Vector& x, int max_it, double tol,
                   const Vector* ref = nullptr) {
  BoxLoopOptions o;
  o.loop.max_iterations = max_it;
  o.loop.tolerance = tol;
  o.reference = ref;
  return solve_box_loop(step, p, x, o);
}

double energy_distance(const Matrix& A, const Vector& a, const Vector& b) {
  const Vector d = a - b;
  return std::sqrt(std::max(0.0, d.dot(A * d)));
}

TEST(MonotoneMultigrid, MonotoneFeasibleAndConvergent) {
  const auto t = obstacle_problem(3, 6);
  const BoxConstrainedProblem p = t.problem();
  TruncatedMonotoneMultigrid mmg(p, t.P);
  for (int l = 1; l < mmg.hierarchy().n_levels(); ++l) EXPECT_TRUE(mmg.monotone_restriction(l));
  Vector x = Vector::Zero(p.size());
  const BoxSolveResult r = run(mmg, p, x, 100, 1e-12);
  std::printf("MMG 129x129 obstacle: %d iterations, rate %.4f, %ld active, %ld coarse cut-backs\n", r.iterations,
              r.rate, r.history.back().active, mmg.coarse_cutbacks());
  EXPECT_TRUE(r.converged) << r.reason;
  EXPECT_EQ(r.energy_increases, 0);
  EXPECT_EQ(p.infeasibility(x), 0.0);
  EXPECT_LE(r.rate, 0.5);
}

TEST(MonotoneMultigrid, AllThreeMethodsAgree) {
  for (bool two_sided : {false, true}) {
    const auto t = obstacle_problem(3, 4, -10.0, two_sided);  // 33x33: projected GS alone is feasible
    const BoxConstrainedProblem p = t.problem();
    Vector x_gs = Vector::Zero(p.size()), x_tn = x_gs, x_mmg = x_gs;
    ProjectedBlockGaussSeidel gs(p, {1, SweepDirection::symmetric});
    TNNMG tn(p, t.P);
    TruncatedMonotoneMultigrid mmg(p, t.P);
    const BoxSolveResult r_gs = run(gs, p, x_gs, 20000, 1e-13);
    const BoxSolveResult r_tn = run(tn, p, x_tn, 100, 1e-13);
    const BoxSolveResult r_mmg = run(mmg, p, x_mmg, 200, 1e-13);
    std::printf("33x33 %s: projected GS %d, TNNMG %d, MMG %d iterations\n", two_sided ? "two-sided" : "one-sided",
                r_gs.iterations, r_tn.iterations, r_mmg.iterations);
    for (const auto* r : {&r_gs, &r_tn, &r_mmg}) {
      EXPECT_TRUE(r->converged) << r->reason;
      EXPECT_EQ(r->energy_increases, 0);
    }
    const double scale = energy_distance(t.A, x_tn, Vector::Zero(p.size()));
    EXPECT_LE(energy_distance(t.A, x_gs, x_tn), 1e-8 * scale);
    EXPECT_LE(energy_distance(t.A, x_mmg, x_tn), 1e-8 * scale);
    EXPECT_LE(energy_distance(t.A, x_gs, x_mmg), 1e-8 * scale);
  }
}

TEST(MonotoneMultigrid, AgreesWithTnnmgOnFineGridsAndBlockProblems) {
  struct Case {
    const char* name;
    BoxTestProblem t;
  };
  std::vector<Case> cases;
  cases.push_back({"obstacle 257x257", obstacle_problem(3, 7)});
  cases.push_back({"2D contact", contact_problem(2, 3, 4)});
  cases.push_back({"2D contact + trust region", contact_problem(2, 3, 3, 0.1, 0.03)});
  cases.push_back({"3D contact", contact_problem(3, 3, 2)});
  for (const auto& c : cases) {
    const BoxConstrainedProblem p = c.t.problem();
    TNNMG tn(p, c.t.P);
    TruncatedMonotoneMultigrid mmg(p, c.t.P);
    Vector x_tn = Vector::Zero(p.size()), x_mmg = x_tn;
    const BoxSolveResult r_tn = run(tn, p, x_tn, 200, 1e-13);
    const BoxSolveResult r_mmg = run(mmg, p, x_mmg, 400, 1e-13, &x_tn);
    std::printf("%-26s: TNNMG %3d iterations (rate %.3f), MMG %3d iterations (error rate %.3f)\n", c.name,
                r_tn.iterations, r_tn.rate, r_mmg.iterations, r_mmg.error_rate);
    EXPECT_TRUE(r_tn.converged) << c.name << ": " << r_tn.reason;
    EXPECT_TRUE(r_mmg.converged) << c.name << ": " << r_mmg.reason;
    EXPECT_EQ(r_tn.energy_increases, 0) << c.name;
    EXPECT_EQ(r_mmg.energy_increases, 0) << c.name;
    EXPECT_EQ(p.infeasibility(x_mmg), 0.0);
    const double scale = energy_distance(c.t.A, x_tn, Vector::Zero(p.size()));
    EXPECT_LE(energy_distance(c.t.A, x_mmg, x_tn), 1e-8 * scale) << c.name;
    EXPECT_LE(r_mmg.history.back().error, 1e-8 * scale) << c.name;
  }
}

TEST(MonotoneMultigrid, WithoutCoarseLevelsItIsProjectedGaussSeidel) {
  const auto t = obstacle_problem(3, 2);
  const BoxConstrainedProblem p = t.problem();
  MonotoneMultigridOptions o;
  o.pre_smoothing = 1;
  o.post_smoothing = 0;
  TruncatedMonotoneMultigrid mmg(p, {}, o);
  ProjectedBlockGaussSeidel gs(p);
  Vector xa = Vector::Zero(p.size()), xb = xa;
  for (int k = 0; k < 5; ++k) {
    mmg.iterate(xa);
    gs.iterate(xb);
  }
  EXPECT_EQ((xa - xb).norm(), 0.0);
}

TEST(MonotoneMultigrid, ConservativeRestrictionStaysMonotone) {
  const auto t = obstacle_problem(3, 5);
  const BoxConstrainedProblem p = t.problem();
  MonotoneMultigridOptions o;
  o.restriction = ObstacleRestriction::conservative;
  TruncatedMonotoneMultigrid cons(p, t.P, o), mono(p, t.P);
  Vector xc = Vector::Zero(p.size()), xm = xc;
  const BoxSolveResult rc = run(cons, p, xc, 400, 1e-12);
  const BoxSolveResult rm = run(mono, p, xm, 400, 1e-12);
  std::printf("MMG 65x65: monotone restriction %d iterations, conservative %d\n", rm.iterations, rc.iterations);
  EXPECT_TRUE(rc.converged) << rc.reason;
  EXPECT_EQ(rc.energy_increases, 0);
  EXPECT_EQ(p.infeasibility(xc), 0.0);
  EXPECT_LE(energy_distance(t.A, xc, xm), 1e-8 * energy_distance(t.A, xm, Vector::Zero(p.size())));

  // A prolongation with negative weights (as after a rotation of vector
  // dofs): the monotone rule is refused, automatic falls back to conservative.
  std::vector<Matrix> P = t.P;
  const int row = (t.n / 2) * t.n + t.n / 2 + 1;  // an interior fine node
  P.back().valuePtr()[P.back().outerIndexPtr()[row]] = -0.25;
  MonotoneMultigridOptions m;
  m.restriction = ObstacleRestriction::monotone;
  EXPECT_THROW(TruncatedMonotoneMultigrid(p, P, m), std::invalid_argument);
  TruncatedMonotoneMultigrid autom(p, P);
  EXPECT_FALSE(autom.monotone_restriction(autom.hierarchy().finest()));
  Vector xa = Vector::Zero(p.size());
  const BoxSolveResult ra = run(autom, p, xa, 50, 1e-10);
  EXPECT_EQ(ra.energy_increases, 0);
  EXPECT_EQ(p.infeasibility(xa), 0.0);
}

TEST(MonotoneMultigrid, DominatingL1DiagonalStaysMonotone) {
  // The finest-level smoother with the ℓ1 variant of a processor-block
  // diagonal (three "processes" in slabs): still monotone, same solution.
  const auto t = obstacle_problem(3, 5, -10.0, true);
  const BoxConstrainedProblem p = t.problem();
  TruncatedMonotoneMultigrid exact(p, t.P), l1(p, t.P);
  l1.set_diagonal(l1_diagonal(p.matrix(), p.block_size(), slab_owners(p.size(), t.n, 3)));
  Vector x_exact = Vector::Zero(p.size()), x = x_exact;
  const BoxSolveResult re = run(exact, p, x_exact, 200, 1e-12);
  const BoxSolveResult r = run(l1, p, x, 200, 1e-12);
  std::printf("MMG 65x65 two-sided: exact diagonal %d iterations, l1 diagonal %d\n", re.iterations, r.iterations);
  EXPECT_TRUE(r.converged) << r.reason;
  EXPECT_EQ(r.energy_increases, 0);
  EXPECT_EQ(p.infeasibility(x), 0.0);
  EXPECT_LE(energy_distance(t.A, x, x_exact), 1e-8 * energy_distance(t.A, x_exact, Vector::Zero(p.size())));
  EXPECT_NE(r.history.front().energy, re.history.front().energy);
  EXPECT_THROW(l1.set_diagonal(BlockDiagonal()), std::invalid_argument);
}

}  // namespace
}  // namespace cmg::solver
