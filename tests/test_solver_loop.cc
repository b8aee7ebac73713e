// The one solver loop (LoopSolver) with pluggable monitors: a user-defined
// monitor sees every iterate with the built-in columns filled and changes no
// result; the loop assembled by hand from its parts reproduces
// solve_box_loop and solve_loop; a non-finite column stops it.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/box_loop.hh"
#include "solver/linear_multigrid.hh"
#include "solver/loop_monitors.hh"
#include "solver/loop_solver.hh"
#include "solver/tnnmg.hh"
#include "test_solver_obstacle.hh"

namespace cmg::solver {
namespace {

using namespace testing;

// A user's monitor: keeps the largest KKT violation of every iterate (its
// own column) and checks what the loop hands it.
class KktMonitor : public LoopMonitor {
 public:
  explicit KktMonitor(const BoxConstrainedProblem& p) : p_(p) {}
  void start(const LoopState& s) override {
    ++starts;
    EXPECT_EQ(s.iteration, 0);
    EXPECT_EQ(s.previous, nullptr);
  }
  void observe(const LoopState& s, IterationRecord& rec) override {
    EXPECT_EQ(s.iteration, static_cast<int>(violation.size()) + 1);
    EXPECT_EQ(rec.iteration, s.iteration);
    // The built-in columns are filled before a user's monitor sees the row.
    EXPECT_NEAR(rec.energy, p_.energy(s.x), 1e-12 * std::abs(rec.energy));
    EXPECT_EQ(rec.active, p_.count_active(s.x));
    ASSERT_NE(s.previous, nullptr);
    ASSERT_NE(s.product, nullptr);  // solve_box_loop keeps A x
    EXPECT_LE((*s.product - p_.matrix() * s.x).norm(), 1e-12 * s.product->norm());
    EXPECT_NEAR(rec.norm, EnergyNorm(p_.matrix())(s.x - *s.previous), 1e-8 * rec.norm + 1e-14);
    Vector r;
    p_.residual(s.x, r);
    double v = 0.0;
    for (int i = 0; i < p_.size(); ++i) {
      if (p_.fixed()[i]) continue;
      if (s.x[i] == p_.lower()[i])
        v = std::max(v, r[i]);
      else if (s.x[i] == p_.upper()[i])
        v = std::max(v, -r[i]);
      else
        v = std::max(v, std::abs(r[i]));
    }
    violation.push_back(v);
  }
  int starts = 0;
  std::vector<double> violation;

 private:
  const BoxConstrainedProblem& p_;
};

void expect_same_history(const SolveResult& a, const SolveResult& b) {
  ASSERT_EQ(a.history.size(), b.history.size());
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.rate, b.rate);
  for (size_t k = 0; k < a.history.size(); ++k) {
    EXPECT_EQ(a.history[k].norm, b.history[k].norm) << k;
    EXPECT_EQ(a.history[k].energy, b.history[k].energy) << k;
    EXPECT_EQ(a.history[k].error, b.history[k].error) << k;
    EXPECT_EQ(a.history[k].active, b.history[k].active) << k;
    EXPECT_EQ(a.history[k].active_changes, b.history[k].active_changes) << k;
  }
}

TEST(LoopSolver, UserMonitorSeesEveryIterateAndChangesNothing) {
  const auto t = obstacle_problem(3, 4, -10.0, true);
  const BoxConstrainedProblem p = t.problem();
  BoxLoopOptions o;
  o.loop.tolerance = 1e-12;
  TNNMG plain_step(p, t.P), watched_step(p, t.P);
  Vector x_plain = Vector::Zero(p.size()), x = x_plain;
  const BoxSolveResult plain = solve_box_loop(plain_step, p, x_plain, o);
  KktMonitor kkt(p);
  const BoxSolveResult watched = solve_box_loop(watched_step, p, x, o, {&kkt});
  EXPECT_TRUE(watched.converged) << watched.reason;
  expect_same_history(plain, watched);
  EXPECT_EQ(x, x_plain);
  EXPECT_EQ(kkt.starts, 1);
  ASSERT_EQ(static_cast<int>(kkt.violation.size()), watched.iterations);
  EXPECT_LE(kkt.violation.back(), 1e-6 * p.rhs().cwiseAbs().maxCoeff());
  EXPECT_LT(kkt.violation.back(), kkt.violation.front());
}

TEST(LoopSolver, AssembledFromItsPartsItIsSolveBoxLoop) {
  const auto t = obstacle_problem(3, 4);
  const BoxConstrainedProblem p = t.problem();
  Vector ref = Vector::Zero(p.size());
  {
    TNNMG tn(p, t.P);
    BoxLoopOptions o;
    o.loop.tolerance = 1e-15;
    o.loop.max_iterations = 40;
    solve_box_loop(tn, p, ref, o);
  }
  BoxLoopOptions o;
  o.loop.tolerance = 1e-12;
  o.reference = &ref;
  TNNMG a(p, t.P), b(p, t.P), c(p, t.P);
  Vector xa = Vector::Zero(p.size()), xb = xa, xc = xa;
  const BoxSolveResult ra = solve_box_loop(a, p, xa, o);

  // The same parts by hand (solve_box_loop projects the start first): bit
  // for bit the same rows.
  p.project(xb);
  p.project(xc);
  IncrementalEnergyNorm kept(p.matrix());
  EnergyMonitor energy(p.matrix(), p.rhs());
  ActiveSetMonitor active(p);
  ReferenceErrorMonitor error(p.matrix(), ref);
  LoopSolver loop(b, kept, o.loop);
  loop.add_monitor(energy);
  loop.add_monitor(active);
  loop.add_monitor(error);
  const SolveResult rb = loop.solve(xb);
  EXPECT_FALSE(loop.broke_down());
  EXPECT_EQ(energy.increases(), ra.energy_increases);
  EXPECT_EQ(error_rate(rb.history), ra.error_rate);
  EXPECT_EQ(rb.history.size(), ra.history.size());
  for (size_t k = 0; k < rb.history.size(); ++k) {
    EXPECT_EQ(rb.history[k].norm, ra.history[k].norm) << k;
    EXPECT_EQ(rb.history[k].energy, ra.history[k].energy) << k;
    EXPECT_EQ(rb.history[k].error, ra.history[k].error) << k;
    EXPECT_EQ(rb.history[k].active_changes, ra.history[k].active_changes) << k;
  }

  // With the norm of the difference the monitors form A x themselves (not
  // TNNMG's b − r + α A c): the same rows up to round-off.
  const EnergyNorm A_norm(p.matrix());
  EnergyLoopNorm diff(A_norm);
  EnergyMonitor energy_c(p.matrix(), p.rhs());
  LoopSolver loop_c(c, diff, o.loop);
  loop_c.add_monitor(energy_c);
  const SolveResult rc = loop_c.solve(xc);
  ASSERT_EQ(rc.history.size(), ra.history.size());
  for (size_t k = 0; k < rc.history.size(); ++k) {
    EXPECT_NEAR(rc.history[k].norm, ra.history[k].norm, 1e-6 * ra.history[k].norm + 1e-12) << k;
    EXPECT_NEAR(rc.history[k].energy, ra.history[k].energy, 1e-13 * std::abs(ra.history[k].energy)) << k;
    EXPECT_EQ(rc.history[k].error, -1.0) << k;  // no reference monitor
  }
}

TEST(LoopSolver, PlainLoopWithAnEnergyMonitor) {
  const auto p = make_problem(2, Pde::laplace, 3, 5);
  LinearMultigrid mg(p.A, p.fixed, p.P, {});
  Vector b = random_vector(p.A.rows(), 4);
  zero_masked(b, p.fixed);
  LinearMultigridStep step(mg, b);
  LoopOptions o;
  o.tolerance = 1e-10;
  Vector x = Vector::Zero(p.A.rows()), y = x;
  const SolveResult plain = solve_loop(step, x, EnergyNorm(p.A), o);

  const EnergyNorm A_norm(p.A);
  EnergyLoopNorm norm(A_norm);
  EnergyMonitor energy(p.A, b);
  LoopSolver loop(step, norm, o);
  loop.add_monitor(energy);
  const SolveResult watched = loop.solve(y);
  EXPECT_TRUE(watched.converged) << watched.reason;
  ASSERT_EQ(watched.history.size(), plain.history.size());
  for (size_t k = 0; k < plain.history.size(); ++k) {
    EXPECT_EQ(watched.history[k].norm, plain.history[k].norm) << k;
    EXPECT_EQ(plain.history[k].energy, 0.0);  // no monitor: the column stays empty
    if (k > 0) {
      // Late rows change J below its round-off.
      EXPECT_LE(watched.history[k].energy,
                watched.history[k - 1].energy + 1e-13 * std::abs(watched.history[k - 1].energy))
          << k;
    }
  }
  EXPECT_EQ(watched.reason, plain.reason);
  EXPECT_EQ(energy.increases(), 0);  // a multigrid cycle is an energy descent
}

// A monitor whose column turns NaN stops the loop like a NaN norm would.
class PoisonedEnergy : public LoopMonitor {
 public:
  void observe(const LoopState& s, IterationRecord& rec) override {
    rec.energy = s.iteration == 3 ? std::nan("") : -1.0 * s.iteration;
  }
};

TEST(LoopSolver, NonFiniteMonitorColumnStopsTheLoop) {
  const auto t = obstacle_problem(3, 4);
  const BoxConstrainedProblem p = t.problem();
  TNNMG tn(p, t.P);
  Vector x = Vector::Zero(p.size());
  const EnergyNorm A_norm(p.matrix());
  EnergyLoopNorm norm(A_norm);
  PoisonedEnergy poison;
  LoopOptions o;
  o.tolerance = 1e-14;
  LoopSolver loop(tn, norm, o);
  loop.add_monitor(poison);
  SolveResult r = loop.solve(x);
  EXPECT_TRUE(loop.broke_down());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_EQ(r.reason, "energy is NaN at iteration 3");

  loop.set_breakdown_reason(
      [](const IterationRecord& rec, const Vector&) { return "poisoned at " + std::to_string(rec.iteration); });
  x.setZero();
  r = loop.solve(x);
  EXPECT_EQ(r.reason, "poisoned at 3");
}

}  // namespace
}  // namespace cmg::solver
