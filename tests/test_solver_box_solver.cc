// solver/box_solver: one interface and a registry for every box-constrained
// solver.
//
// Asserted: every registered name solves the same obstacle and 2D contact
// problems to the same solution (energy-norm agreement to 1e-7), with the
// reference error monitored in the history for all of them, PDAS included;
// the monotone ones never increase the energy; an ℓ1-dominated diagonal and
// a user-defined linear correction reach the solvers through the registry's
// options (the solution is the same, the first iterate is not); unknown
// names are refused with the known ones listed.
#include <gtest/gtest.h>

#include "solver/box_solver.hh"
#include "test_solver_obstacle.hh"

namespace cmg::solver::testing {
namespace {

BoxLoopOptions tight(const Vector* reference = nullptr) {
  BoxLoopOptions o;
  o.loop.tolerance = 1e-12;
  o.loop.max_iterations = 20000;
  o.loop.relative_to_iterate = true;
  o.reference = reference;
  return o;
}

TEST(BoxSolver, EveryRegisteredSolverReachesTheSameSolution) {
  for (int c = 0; c < 2; ++c) {
    const BoxTestProblem t = c == 0 ? obstacle_problem(3, 2) : contact_problem(2, 3, 2);
    const BoxConstrainedProblem p = t.problem();
    const EnergyNorm norm(p.matrix());
    Vector ref = Vector::Zero(p.size());
    ASSERT_TRUE(make_box_solver("tnnmg", p, t.P)->solve(ref, tight()).converged);
    for (const std::string& name : box_solver_names()) {
      auto s = make_box_solver(name, p, t.P);
      EXPECT_EQ(s->name(), name);
      Vector x = Vector::Zero(p.size());
      const BoxSolveResult r = s->solve(x, tight(&ref));
      EXPECT_TRUE(r.converged) << name << ": " << r.reason;
      EXPECT_LE(norm(x - ref), 1e-7 * norm(ref)) << name;
      ASSERT_FALSE(r.history.empty());
      EXPECT_GE(r.history.back().error, 0.0) << name;  // the reference monitor ran
      EXPECT_LE(r.history.back().error, 1e-7 * norm(ref)) << name;
      if (name.rfind("pdas", 0) != 0) {
        EXPECT_EQ(r.energy_increases, 0) << name;
      }
    }
  }
}

TEST(BoxSolver, InjectedDiagonalAndCorrectionReachTheSolver) {
  const BoxTestProblem t = contact_problem(2, 3, 3);
  const BoxConstrainedProblem p = t.problem();
  const EnergyNorm norm(p.matrix());
  Vector ref = Vector::Zero(p.size());
  const BoxSolveResult r0 = make_box_solver("tnnmg", p, t.P)->solve(ref, tight());
  BoxSolverOptions o;
  o.smoother_diagonal = l1_diagonal(p.matrix(), p.block_size(), slab_owners(p.size() / p.block_size(), t.n, 3));
  int made = 0;
  o.linear_correction = [&made]() {
    ++made;
    return std::make_unique<PcgCorrection>(2);
  };
  for (const std::string name : {"tnnmg", "mmg", "pgs"}) {
    Vector x = Vector::Zero(p.size());
    const BoxSolveResult r = make_box_solver(name, p, t.P, o)->solve(x, tight());
    EXPECT_TRUE(r.converged) << name << ": " << r.reason;
    EXPECT_EQ(r.energy_increases, 0) << name;
    EXPECT_LE(norm(x - ref), 1e-7 * norm(ref)) << name;
    if (name == "tnnmg") {
      EXPECT_NE(r.history.front().energy, r0.history.front().energy);
    }
  }
  EXPECT_EQ(made, 1);  // tnnmg only
}

TEST(BoxSolver, UnknownNamesListTheKnownOnes) {
  const BoxTestProblem t = obstacle_problem(3, 1);
  const BoxConstrainedProblem p = t.problem();
  try {
    make_box_solver("newton", p, t.P);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tnnmg, mmg, pgs, pdas-cholmod, pdas-mg"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(is_box_solver("pdas-mg"));
  EXPECT_FALSE(is_box_solver("mg-cg"));
}

}  // namespace
}  // namespace cmg::solver::testing
