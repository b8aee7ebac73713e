// Primal-dual active set (pdas-cholmod, pdas-mg): agreement with TNNMG on the
// FD obstacle problem over several levels and on elastic contact problems,
// step counts per level, honest failure (cycling) on a box problem whose
// matrix is far from an M-matrix, and the bookkeeping of the result.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "solver/box_loop.hh"
#include "solver/primal_dual_active_set.hh"
#include "solver/tnnmg.hh"
#include "test_solver_obstacle.hh"

namespace cmg::solver {
namespace {

using namespace testing;

double energy_distance(const Matrix& A, const Vector& a, const Vector& b) { return EnergyNorm(A)(a - b); }

// TNNMG to round-off: the reference every PDAS result is checked against.
BoxSolveResult tnnmg_solve(const BoxConstrainedProblem& p, std::vector<Matrix> P, Vector& x, int max_iterations = 100) {
  TNNMG tn(p, std::move(P));
  x = Vector::Zero(p.size());
  BoxLoopOptions o;
  o.loop.max_iterations = max_iterations;
  o.loop.tolerance = 1e-14;
  return solve_box_loop(tn, p, x, o);
}

PdasOptions options(PdasOptions::Inner inner, double c = 1.0) {
  PdasOptions o;
  o.inner = inner;
  o.c = c;
  return o;
}

// Non-fixed dofs whose side (lower/upper/inactive) differs between the PDAS
// active set and the dofs at which the TNNMG solution sits on a bound.
long active_set_mismatches(const BoxConstrainedProblem& p, const PrimalDualActiveSet& pdas, const Vector& x_ref) {
  long mismatches = 0;
  for (int i = 0; i < p.size(); ++i) {
    if (p.fixed()[i]) continue;
    const int ref = x_ref[i] == p.lower()[i] ? -1 : (x_ref[i] == p.upper()[i] ? 1 : 0);
    mismatches += ref != pdas.active_sides()[i];
  }
  return mismatches;
}

struct Comparison {
  PdasResult result;
  double setup_seconds = 0.0;  ///< CHOLMOD analysis or multigrid hierarchy
  double distance = 0.0;       ///< ‖x − x_ref‖_A / ‖x_ref‖_A
  long mismatches = 0;
};

Comparison run_and_compare(const BoxTestProblem& t, const BoxConstrainedProblem& p, const Vector& x_ref,
                           PdasOptions o) {
  PrimalDualActiveSet pdas(p, t.P, std::move(o));
  Vector x = Vector::Zero(p.size());
  Comparison c;
  c.result = pdas.solve(x);
  c.setup_seconds = pdas.setup_seconds();
  c.distance = energy_distance(t.A, x, x_ref) / energy_distance(t.A, x_ref, Vector::Zero(p.size()));
  c.mismatches = active_set_mismatches(p, pdas, x_ref);
  return c;
}

void expect_agreement(const Comparison& c, const char* what) {
  EXPECT_TRUE(c.result.converged) << what << ": " << c.result.reason;
  EXPECT_EQ(c.result.stop, PdasStop::converged) << what;
  EXPECT_LE(c.distance, 1e-8) << what;
  EXPECT_EQ(c.mismatches, 0) << what;
  EXPECT_LE(c.result.infeasibility, 1e-12) << what;
  EXPECT_LE(c.result.final_norm, 1e-10) << what;
}

TEST(Pdas, ObstacleProblemAgreesWithTnnmgOverLevels) {
  std::printf(
      "FD obstacle problem from x = 0, c = 1. Times in s: PDAS set-up + solve, of which "
      "factorisations (cholmod) or CG (mg); TNNMG is the reference run to 1e-14.\n");
  std::printf(
      "  obstacle  grid      dofs  active | TNNMG its  time | pdas-cholmod steps  setup+solve "
      "(factor) | pdas-mg steps CG  setup+solve (CG)\n");
  for (bool two_sided : {false, true}) {
    for (int L = 3; L <= 7; ++L) {  // 17² ... 257²
      if (two_sided && L > 5) break;
      const auto t = obstacle_problem(3, L, -10.0, two_sided);
      const BoxConstrainedProblem p = t.problem();
      Vector x_ref;
      const auto t0 = std::chrono::steady_clock::now();
      const BoxSolveResult r_ref = tnnmg_solve(p, t.P, x_ref);
      const double t_ref = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ASSERT_TRUE(r_ref.converged) << r_ref.reason;
      const Comparison ch = run_and_compare(t, p, x_ref, options(PdasOptions::Inner::cholmod));
      const Comparison mg = run_and_compare(t, p, x_ref, options(PdasOptions::Inner::multigrid));
      std::printf(
          "  %s %3dx%-3d %6d %7ld | %5d %7.3f | %8d %8.3f+%6.3f (%6.3f) | %7d %3ld %6.3f+%6.3f "
          "(%6.3f)\n",
          two_sided ? "two-sided" : "one-sided", t.n, t.n, p.size(), p.count_active(x_ref), r_ref.iterations, t_ref,
          ch.result.iterations, ch.setup_seconds, ch.result.timings.total, ch.result.timings.factorization,
          mg.result.iterations, mg.result.inner_iterations, mg.setup_seconds, mg.result.timings.total,
          mg.result.timings.inner_solve);
      expect_agreement(ch, "pdas-cholmod");
      expect_agreement(mg, "pdas-mg");
      EXPECT_LE(std::abs(ch.result.iterations - mg.result.iterations), 2);
      EXPECT_EQ(mg.result.inner_not_converged, 0);
    }
  }
}

TEST(Pdas, ElasticContactAgreesWithTnnmg) {
  struct Case {
    const char* name;
    BoxTestProblem t;
  };
  std::vector<Case> cases;
  cases.push_back({"2D contact 65x65", contact_problem(2, 3, 5)});
  cases.push_back({"2D contact + trust region 33x33", contact_problem(2, 3, 4, 0.1, 0.03)});
  cases.push_back({"3D contact 9x9x9", contact_problem(3, 3, 2)});
  for (const auto& [what, t] : cases) {
    const BoxConstrainedProblem p = t.problem();
    Vector x_ref;
    const BoxSolveResult r_ref = tnnmg_solve(p, t.P, x_ref, 300);
    ASSERT_TRUE(r_ref.converged) << what << ": " << r_ref.reason;
    const Comparison ch = run_and_compare(t, p, x_ref, options(PdasOptions::Inner::cholmod));
    const Comparison mg = run_and_compare(t, p, x_ref, options(PdasOptions::Inner::multigrid));
    std::printf(
        "%s (%d dofs, %ld active): TNNMG %d its, pdas-cholmod %d steps (%.3f s factorising), "
        "pdas-mg %d steps / %ld CG its (%.3f s)\n",
        what, p.size(), p.count_active(x_ref), r_ref.iterations, ch.result.iterations, ch.result.timings.factorization,
        mg.result.iterations, mg.result.inner_iterations, mg.result.timings.inner_solve);
    expect_agreement(ch, what);
    expect_agreement(mg, what);
    EXPECT_LE(std::abs(ch.result.iterations - mg.result.iterations), 2) << what;
  }
}

TEST(Pdas, HistoryAndTimingsAreFilledIn) {
  const auto t = obstacle_problem(3, 5);
  const BoxConstrainedProblem p = t.problem();
  for (auto inner : {PdasOptions::Inner::cholmod, PdasOptions::Inner::multigrid}) {
    PrimalDualActiveSet pdas(p, t.P, options(inner));
    EXPECT_EQ(pdas.name(), inner == PdasOptions::Inner::cholmod ? "pdas-cholmod" : "pdas-mg");
    EXPECT_EQ(pdas_inner_from_name(pdas.name()), inner);
    Vector x = Vector::Zero(p.size());
    const PdasResult r = pdas.solve(x);
    ASSERT_TRUE(r.converged) << r.reason;
    ASSERT_EQ(r.history.size(), static_cast<size_t>(r.iterations) + 1);
    ASSERT_EQ(r.steps.size(), static_cast<size_t>(r.iterations));
    EXPECT_EQ(r.history[0].active, -1);
    EXPECT_EQ(r.history[1].active_changes, r.history[1].active);  // from the empty set
    long inner_sum = 0;
    for (int k = 1; k <= r.iterations; ++k) {
      const IterationRecord& h = r.history[k];
      EXPECT_EQ(h.iteration, k);
      EXPECT_EQ(h.active, r.steps[k - 1].lower + r.steps[k - 1].upper);
      if (inner == PdasOptions::Inner::cholmod) {
        EXPECT_EQ(h.inner_iterations, -1);
        EXPECT_GT(r.steps[k - 1].factorization_seconds, 0.0);
      } else {
        EXPECT_GE(h.inner_iterations, 0);
        inner_sum += h.inner_iterations;
        EXPECT_GE(r.steps[k - 1].forcing, 0.0);  // 0: unchanged set, solved to the end
        EXPECT_LE(r.steps[k - 1].forcing, pdas.options().forcing_max);
      }
    }
    EXPECT_EQ(inner_sum, inner == PdasOptions::Inner::cholmod ? 0 : r.inner_iterations);
    // The last step found the final set: the set it used is the one confirmed.
    EXPECT_EQ(r.history.back().active, p.count_active(x));
    EXPECT_NEAR(r.history.back().energy, p.energy(x), 1e-12 * std::abs(p.energy(x)));
    EXPECT_GT(pdas.setup_seconds(), 0.0);
    EXPECT_GE(r.timings.total, r.timings.factorization + r.timings.inner_solve);
    EXPECT_GT(r.timings.inner_solve, 0.0);

    // Warm start from the solution: one step confirms the active set.
    const PdasResult again = pdas.solve(x);
    EXPECT_TRUE(again.converged) << again.reason;
    EXPECT_EQ(again.iterations, 1);
  }
}

// A nearly incompressible elastic block (λ/μ = 1000, P1 on the Freudenthal
// mesh of the unit square, clamped at the bottom) whose free top-left corner
// is held in small boxes: both components of the corner node and of the node
// below it and the x-component of their right neighbours, with point loads
// there. Eliminating the free dofs leaves a 6×6 box-constrained problem whose
// matrix (the Schur complement) is dense, strongly coupled and has couplings
// of both signs that no sign change of variables turns into an M-matrix —
// the situation of Ben Gharbia & Gilbert's cycling examples. The data below
// were picked from random draws (about a third of which make PDAS cycle at
// λ/μ = 1000); at λ/μ = 100 the same data are harmless.
BoxTestProblem corner_box_problem(int L, double lambda) {
  BoxTestProblem p;
  const Grid g{2, fine_n(3, L)};
  p.n = g.n;
  p.bs = 2;
  p.A = assemble(g, Pde::elasticity, lambda, 1.0);
  const long N = p.A.rows();
  p.b = Vector::Zero(N);
  p.lo = Vector::Constant(N, -kInf);
  p.hi = Vector::Constant(N, kInf);
  for (long node = 0; node < g.nodes(); ++node)
    if (g.coords(node)[1] == 0) {
      p.lo.segment(2 * node, 2).setZero();
      p.hi.segment(2 * node, 2).setZero();
    }
  const long top = g.n - 1, corner = g.index({0, static_cast<int>(top), 0}),
             below = g.index({0, static_cast<int>(top - 1), 0});
  const long dofs[6] = {2 * corner, 2 * corner + 1, 2 * (corner + 1), 2 * below, 2 * below + 1, 2 * (below + 1)};
  // {load, lower bound, box width}; bounds in units of 0.01.
  const double data[6][3] = {{-0.71, -0.85, 0.87}, {0.05, -0.39, 1.85}, {0.51, -0.39, 1.39},
                             {0.56, -0.08, 1.29},  {0.78, -0.65, 1.88}, {0.68, -0.69, 1.11}};
  for (int k = 0; k < 6; ++k) {
    p.b[dofs[k]] = data[k][0];
    p.lo[dofs[k]] = 0.01 * data[k][1];
    p.hi[dofs[k]] = p.lo[dofs[k]] + 0.01 * data[k][2];
  }
  p.P = prolongations(2, 3, L, 2);
  return p;
}

TEST(Pdas, CyclesHonestlyWhereTheMatrixIsFarFromAnMMatrix) {
  for (int L : {2, 3}) {
    const auto t = corner_box_problem(L, 1000.0);
    const BoxConstrainedProblem p = t.problem();
    Vector x_ref;
    // Slow (rate ≈ 0.97: P1 elasticity near incompressibility locks the
    // multigrid), but monotone and convergent.
    const BoxSolveResult r_ref = tnnmg_solve(p, t.P, x_ref, 3000);
    std::printf("corner boxes %dx%d, λ/μ = 1000: TNNMG %s in %d iterations (rate %.3f, %ld active)\n", t.n, t.n,
                r_ref.converged ? "converged" : "FAILED", r_ref.iterations, r_ref.rate, p.count_active(x_ref));
    ASSERT_TRUE(r_ref.converged) << r_ref.reason;
    EXPECT_EQ(r_ref.energy_increases, 0);
    EXPECT_EQ(p.infeasibility(x_ref), 0.0);
    for (auto inner : {PdasOptions::Inner::cholmod, PdasOptions::Inner::multigrid}) {
      for (double c : {1e6, 1.0}) {
        PdasOptions o = options(inner, c);
        o.max_steps = 60;
        const Comparison r = run_and_compare(t, p, x_ref, o);
        std::printf("  %s c = %g: %s after %d steps: %s\n", name(inner), c, name(r.result.stop), r.result.iterations,
                    r.result.reason.c_str());
        if (r.result.converged) {
          // A claimed success must be the solution, whatever the variant.
          EXPECT_LE(r.distance, 1e-8) << name(inner) << " claims convergence to a wrong point";
          EXPECT_EQ(r.mismatches, 0);
        }
        if (inner == PdasOptions::Inner::cholmod) {
          // Exact PDAS repeats an earlier active set here, whatever c.
          EXPECT_FALSE(r.result.converged);
          EXPECT_EQ(r.result.stop, PdasStop::cycling);
          EXPECT_NE(r.result.reason.find("cycling"), std::string::npos) << r.result.reason;
          EXPECT_GE(r.result.cycle_first_step, 1);
          EXPECT_LT(r.result.cycle_first_step, r.result.iterations + 1);
          // ... and the iterate it leaves behind is indeed not the solution.
          EXPECT_GT(r.result.final_norm, 1e-6);
          EXPECT_GT(r.distance, 1e-6);
        } else {
          EXPECT_TRUE(r.result.converged || r.result.stop == PdasStop::cycling || r.result.stop == PdasStop::max_steps)
              << r.result.reason;
        }
      }
    }
  }
  // Control: the same data on a compressible block (λ/μ = 100) are solved.
  const auto t = corner_box_problem(2, 100.0);
  const BoxConstrainedProblem p = t.problem();
  Vector x_ref;
  ASSERT_TRUE(tnnmg_solve(p, t.P, x_ref, 300).converged);
  expect_agreement(run_and_compare(t, p, x_ref, options(PdasOptions::Inner::cholmod, 1e6)), "control λ/μ = 100");
}

TEST(Pdas, SingularTruncatedHierarchyIsAnInnerFailureNotACrash) {
  // With c = 1000 the first step of the two-sided problem freezes nearly
  // every dof; the few free fine dofs can leave coarse basis functions
  // linearly dependent, so the truncated coarsest matrix may be singular.
  // pdas-mg must then say so (or, should the hierarchy cope, be right).
  const auto t = obstacle_problem(3, 3, -10.0, true);
  const BoxConstrainedProblem p = t.problem();
  PrimalDualActiveSet pdas(p, t.P, options(PdasOptions::Inner::multigrid, 1e3));
  Vector x = Vector::Zero(p.size());
  const PdasResult r = pdas.solve(x);
  std::printf("pdas-mg, c = 1000, two-sided 17x17: %s (%s)\n", name(r.stop), r.reason.c_str());
  if (r.converged) {
    Vector x_ref;
    ASSERT_TRUE(tnnmg_solve(p, t.P, x_ref).converged);
    EXPECT_LE(energy_distance(t.A, x, x_ref), 1e-8 * energy_distance(t.A, x_ref, 0 * x_ref));
  } else {
    EXPECT_EQ(r.stop, PdasStop::inner_failure) << r.reason;
    EXPECT_NE(r.reason.find("multigrid"), std::string::npos) << r.reason;
  }
}

TEST(Pdas, StepLimitAndBadDataAreReported) {
  const auto t = obstacle_problem(3, 4);
  const BoxConstrainedProblem p = t.problem();
  PdasOptions o = options(PdasOptions::Inner::cholmod);
  o.max_steps = 1;
  PrimalDualActiveSet pdas(p, t.P, o);
  Vector x = Vector::Zero(p.size());
  const PdasResult r = pdas.solve(x);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.stop, PdasStop::max_steps);
  EXPECT_NE(r.reason.find("maximum number of steps"), std::string::npos) << r.reason;
  EXPECT_EQ(r.iterations, 1);

  auto bad = obstacle_problem(3, 3);
  bad.b[40] = std::nan("");
  const BoxConstrainedProblem pb = bad.problem();
  for (auto inner : {PdasOptions::Inner::cholmod, PdasOptions::Inner::multigrid}) {
    PrimalDualActiveSet nan_solver(pb, bad.P, options(inner));
    Vector y = Vector::Zero(pb.size());
    const PdasResult rb = nan_solver.solve(y);
    EXPECT_FALSE(rb.converged) << name(inner);
    EXPECT_TRUE(rb.stop == PdasStop::diverged || rb.stop == PdasStop::inner_failure)
        << name(inner) << ": " << rb.reason;
  }

  EXPECT_THROW(PrimalDualActiveSet(p, {}, options(PdasOptions::Inner::cholmod, 0.0)), std::invalid_argument);
  EXPECT_THROW(pdas_inner_from_name("pdas-gmres"), std::invalid_argument);
  Vector wrong(3);
  EXPECT_THROW(pdas.solve(wrong), std::invalid_argument);
}

TEST(Pdas, InexactInnerSolvesStopAtTheCgLimitWithoutFailing) {
  // A tiny CG budget: every step is an inexact Newton step; the result counts
  // the solves that hit the limit and the method still ends honestly.
  const auto t = obstacle_problem(3, 5);
  const BoxConstrainedProblem p = t.problem();
  PdasOptions o = options(PdasOptions::Inner::multigrid);
  o.cg.max_iterations = 1;
  o.max_steps = 200;
  PrimalDualActiveSet pdas(p, t.P, o);
  Vector x = Vector::Zero(p.size());
  const PdasResult r = pdas.solve(x);
  std::printf("pdas-mg with 1 CG iteration per step: %s after %d steps, %ld capped solves\n", name(r.stop),
              r.iterations, r.inner_not_converged);
  EXPECT_GT(r.inner_not_converged, 0);
  if (r.converged) {
    Vector x_ref;
    ASSERT_TRUE(tnnmg_solve(p, t.P, x_ref).converged);
    EXPECT_LE(energy_distance(t.A, x, x_ref), 1e-8 * energy_distance(t.A, x_ref, 0 * x_ref));
  }
}

}  // namespace
}  // namespace cmg::solver
