// Large-deformation contact (contact/large_deformation.hh): the outer
// trust-region loop around TNNMG against a moving rigid plane.
//
// Exact homogeneous compression: the unit cube of compressible neo-Hooke
// (E = 1, ν = 0.3) on rollers at x = 0, y = 0, z = 0, pressed without
// friction by a rigid plane moving down from z = 1 to z = λ1. The state is
// homogeneous, F = diag(s, s, λ1), with the lateral stretch s from
// P22 = μ (s − 1/s) + λ ln J / s = 0 (J = λ1 s²) and the nominal stress
// P11 = μ (λ1 − 1/λ1) + λ ln J / λ1; trilinear and linear elements contain
// it exactly, so the discrete solution must reproduce it to the solver's
// tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "contact/contact_problem.hh"
#include "contact/hyperelastic_energy.hh"
#include "contact/large_deformation.hh"
#include "contact/obstacle.hh"
#include "contact/sparsity.hh"
#include "test_contact_meshes.hh"

namespace cmg::contact {
namespace {

using grid::CellType;

struct Compression {
  double stretch, stress;
};

// The closed form, by Newton's method on P22(s) = 0.
Compression neo_hooke_compression(double lambda1, double young, double poisson) {
  const NeoHookeMaterial m{young, poisson};
  const double mu = m.mu(), lam = m.lambda();
  double s = 1.0;
  for (int it = 0; it < 50; ++it) {
    const double f = mu * (s * s - 1.0) + lam * std::log(lambda1 * s * s);  // s · P22
    const double df = 2.0 * mu * s + 2.0 * lam / s;
    s -= f / df;
  }
  const double J = lambda1 * s * s;
  return {s, mu * (lambda1 - 1.0 / lambda1) + lam * std::log(J) / lambda1};
}

TEST(LargeDeformation, ClosedFormOfHomogeneousCompression) {
  // The figures of the issue (DESIGN's verification references).
  const double lambda1[] = {0.9, 0.7, 0.5};
  const double stretch[] = {1.031702, 1.107935, 1.210767};
  const double stress[] = {-0.108722, -0.405230, -0.935352};
  for (int k = 0; k < 3; ++k) {
    const Compression c = neo_hooke_compression(lambda1[k], 1.0, 0.3);
    EXPECT_NEAR(c.stretch, stretch[k], 1e-6);
    EXPECT_NEAR(c.stress, stress[k], 1e-6);
  }
}

TEST(LargeDeformation, HomogeneousCompressionOfANeoHookeCube) {
  for (CellType type : {CellType::hex8, CellType::tet4}) {
    const grid::GridHierarchy hierarchy(test::structured_mesh(type, 2), 1);
    const int level = 1;
    std::vector<BoundaryCondition> bcs(3);
    const char* names[] = {"left", "bottom", "front"};  // x = 0, y = 0, z = 0
    for (int a = 0; a < 3; ++a) {
      bcs[a].boundary = names[a];
      bcs[a].kind = BoundaryCondition::Kind::dirichlet;
      bcs[a].value[a] = Expression(0.0);
    }
    for (double lambda1 : {0.9, 0.7, 0.5}) {
      SCOPED_TRACE(std::string(grid::name(type)) + " lambda1 = " + std::to_string(lambda1));
      LargeDeformationProblem problem(hierarchy, level, {{1, NeoHookeMaterial{1.0, 0.3}}}, bcs, VectorExpression());
      problem.set_obstacle(make_plane_obstacle({0, 0, 1}, {0, 0, -1}), {"back"}, RigidMotion{{0, 0, lambda1 - 1.0}});
      LargeDeformationOptions o;
      o.load_steps = 5;
      const LargeDeformationResult r = problem.solve(o);
      if (!r.converged)  // the history says why
        for (const auto& h : r.history)
          std::printf(
              "step %d t %.4f it %d radius %.3g shift %g rho %.3g E %.6g theta %.3g |d| %.3g inner %d%s %s %s\n",
              h.load_step, h.load, h.iteration, h.radius, h.shift, h.rho, h.energy, h.infeasibility, h.step_norm,
              h.inner_iterations, h.inner_converged ? "" : " (not converged)", h.accepted ? "accepted" : "rejected",
              h.note.c_str());
      ASSERT_TRUE(r.converged) << r.reason;
      const Compression c = neo_hooke_compression(lambda1, 1.0, 0.3);
      const grid::Mesh& mesh = problem.mesh();
      double worst = 0.0;
      for (int p = 0; p < mesh.n_nodes(); ++p) {
        const auto& x = mesh.nodes[p];
        const double exact[3] = {(c.stretch - 1.0) * x[0], (c.stretch - 1.0) * x[1], (lambda1 - 1.0) * x[2]};
        for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(r.u[3 * p + i] - exact[i]));
      }
      EXPECT_LT(worst, 1e-8);
      const LoadStepResult& last = r.steps.back();
      EXPECT_NEAR(last.contact_force[2], c.stress, 1e-6);  // the plane pushes down on the unit top face
      EXPECT_NEAR(last.contact_force[0], 0.0, 1e-8);
      EXPECT_EQ(last.active_nodes, 25);  // the 5 × 5 nodes of the top face
      int outer = 0, inner = 0;
      for (const auto& s : r.steps) outer = std::max(outer, s.outer_iterations), inner += s.inner_iterations;
      std::printf(
          "%s, lambda1 = %.1f: %zu load steps, at most %d outer iterations per step, %d inner in all, "
          "force %.6f (closed form %.6f)\n",
          grid::name(type), lambda1, r.steps.size(), outer, inner, last.contact_force[2], c.stress);
      EXPECT_LE(outer, 15);
    }
  }
}

// The compressed cube of HomogeneousCompressionOfANeoHookeCube (hex8, level 1).
struct CompressedCube {
  grid::GridHierarchy hierarchy{test::structured_mesh(CellType::hex8, 2), 1};
  std::vector<BoundaryCondition> bcs = [] {
    std::vector<BoundaryCondition> b(3);
    const char* names[] = {"left", "bottom", "front"};
    for (int a = 0; a < 3; ++a) {
      b[a].boundary = names[a];
      b[a].kind = BoundaryCondition::Kind::dirichlet;
      b[a].value[a] = Expression(0.0);
    }
    return b;
  }();
  LargeDeformationProblem problem(double lambda1) const {
    LargeDeformationProblem p(hierarchy, 1, {{1, NeoHookeMaterial{1.0, 0.3}}}, bcs, VectorExpression());
    p.set_obstacle(make_plane_obstacle({0, 0, 1}, {0, 0, -1}), {"back"}, RigidMotion{{0, 0, lambda1 - 1.0}});
    return p;
  }
};

// ‖a − b‖ in the energy norm of the Hessian at b, relative to ‖b‖.
double relative_energy_difference(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                                  const solver::Vector& a, const solver::Vector& b) {
  solver::Matrix H = stiffness_pattern(mesh, mesh.dim);
  add_hyperelastic_hessian(mesh, materials, b, H);
  const solver::Vector e = a - b;
  return std::sqrt(std::abs(e.dot(H * e)) / b.dot(H * b));
}

// Every boundary of a neo-Hooke cube follows one rigid motion (a turn by
// 120° about the diagonal, while the path lowers and shifts it): the body
// must follow rigidly at every load step, with no strain energy. Scaling
// the values at t = 1 linearly with t instead would squeeze the body
// through shrunken positions (R(t) x is not t R x).
TEST(LargeDeformation, ABoundaryMovedRigidlyCarriesTheBodyAlongAtEveryLoadStep) {
  const grid::GridHierarchy hierarchy(test::structured_mesh(CellType::hex8, 3), 0);
  RigidMotion motion;
  motion.angle = 2 * M_PI / 3;
  motion.axis = {1, 1, 1};
  motion.centre = {0.5, 0.5, 0.5};
  motion.path = {{0.5, 0, 0, -0.4}, {1.0, 0.6, 0, -0.4}};
  std::vector<BoundaryCondition> bcs;
  for (const char* name : {"left", "right", "bottom", "top", "front", "back"}) {
    BoundaryCondition bc{name, BoundaryCondition::Kind::dirichlet, {}};
    bc.motion = motion;
    bcs.push_back(bc);
  }
  const LargeDeformationProblem problem(hierarchy, 0, {{1, NeoHookeMaterial{1.0, 0.3}}}, bcs, VectorExpression());
  LargeDeformationOptions o;
  o.load_steps = 4;
  const LargeDeformationResult r = problem.solve(o);
  ASSERT_TRUE(r.converged) << r.reason;
  ASSERT_GE(r.steps.size(), 4u);  // a turn of 30° per step may be halved
  EXPECT_EQ(r.steps.back().load, 1.0);
  for (const auto& s : r.steps) EXPECT_LT(std::abs(s.energy), 1e-12) << "load " << s.load;
  const grid::Mesh& m = problem.mesh();
  double worst = 0.0;
  for (int p = 0; p < m.n_nodes(); ++p)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(r.u[3 * p + c] - rigid_displacement(motion, m.nodes[p], 1.0, c)));
  EXPECT_LT(worst, 1e-9);  // the interior node too
}

// The back face of a cube of 4 × 4 × 4 cells (h = 0.25) is pushed in by 0.4
// in one load step: moving the boundary values alone turns the cells next
// to it inside out before the first outer iteration. The attempt is in the
// history as an "inverted start" (the reason of the failure names it); with
// halvings allowed the load path gets there in smaller steps, to the
// homogeneous state.
TEST(LargeDeformation, ALoadStepWhoseBoundaryIncrementInvertsACellIsHalvedWithItsReason) {
  const CompressedCube cube;
  std::vector<BoundaryCondition> bcs = cube.bcs;
  BoundaryCondition back{"back", BoundaryCondition::Kind::dirichlet, {}};
  back.value[2] = Expression(-0.4);
  bcs.push_back(back);
  const LargeDeformationProblem problem(cube.hierarchy, 1, {{1, NeoHookeMaterial{1.0, 0.3}}}, bcs, VectorExpression());
  LargeDeformationOptions o;
  o.load_steps = 1;
  o.max_halvings = 0;
  const LargeDeformationResult once = problem.solve(o);
  EXPECT_FALSE(once.converged);
  ASSERT_EQ(once.history.size(), 1u);
  EXPECT_EQ(once.history[0].note, "inverted start");
  EXPECT_FALSE(std::isfinite(once.history[0].energy));
  EXPECT_NE(once.reason.find("1 inverted start"), std::string::npos) << once.reason;

  o.max_halvings = 3;
  const LargeDeformationResult r = problem.solve(o);
  ASSERT_TRUE(r.converged) << r.reason;
  EXPECT_GE(r.steps[0].halvings_before, 1);
  EXPECT_EQ(r.history.front().note, "inverted start");
  // The homogeneous state: u_z = −0.4 z and one lateral stretch everywhere.
  const grid::Mesh& m = problem.mesh();
  const double stretch = r.u[3 * 1] / m.nodes[1][0];  // node 1 lies on the x axis
  for (int p = 0; p < m.n_nodes(); ++p) {
    EXPECT_NEAR(r.u[3 * p + 2], -0.4 * m.nodes[p][2], 1e-8) << "node " << p;
    EXPECT_NEAR(r.u[3 * p + 0], stretch * m.nodes[p][0], 1e-8) << "node " << p;
  }
  EXPECT_GT(stretch, 0.05);  // the cube bulges sideways
}

TEST(LargeDeformation, NewtonAndInnerPdasReachTheTrustRegionState) {
  // Both outer loops, each with inner TNNMG and inner pdas-mg, reach the
  // same state; Newton needs no more load steps here (no indefiniteness).
  const CompressedCube cube;
  const LargeDeformationProblem problem = cube.problem(0.6);
  const std::map<int, HyperelasticMaterial> materials{{1, NeoHookeMaterial{1.0, 0.3}}};
  LargeDeformationOptions o;
  o.load_steps = 4;
  const LargeDeformationResult reference = problem.solve(o);
  ASSERT_TRUE(reference.converged) << reference.reason;
  for (OuterLoop outer : {OuterLoop::trust_region, OuterLoop::newton})
    for (const char* inner : {"tnnmg", "pdas-mg"}) {
      SCOPED_TRACE(std::string(outer == OuterLoop::newton ? "newton" : "trust-region") + " / " + inner);
      o.outer = outer;
      o.inner_solver = inner;
      const LargeDeformationResult r = problem.solve(o);
      ASSERT_TRUE(r.converged) << r.reason;
      EXPECT_LT(relative_energy_difference(problem.mesh(), materials, r.u, reference.u), 1e-8);
      EXPECT_NEAR(r.steps.back().contact_force[2], reference.steps.back().contact_force[2], 1e-9);
      if (outer == OuterLoop::newton)
        for (const auto& h : r.history) EXPECT_TRUE(std::isinf(h.radius));  // no trust region
    }
}

TEST(LargeDeformation, RestartFromALoadStepRepeatsTheUninterruptedRun) {
  const CompressedCube cube;
  const LargeDeformationProblem problem = cube.problem(0.6);
  LargeDeformationOptions o;
  o.load_steps = 4;
  std::vector<LoadPathState> states;
  const LargeDeformationResult full = problem.solve(o, [&](const LoadPathState& s) { states.push_back(s); });
  ASSERT_TRUE(full.converged) << full.reason;
  ASSERT_EQ(states.size(), 4u);
  EXPECT_DOUBLE_EQ(states[1].done, 0.5);
  const LargeDeformationResult resumed = problem.solve(o, {}, &states[1]);
  ASSERT_TRUE(resumed.converged) << resumed.reason;
  EXPECT_EQ(resumed.steps.size(), full.steps.size());  // the earlier steps carried over
  EXPECT_LE((resumed.u - full.u).lpNorm<Eigen::Infinity>(), 1e-12 * full.u.lpNorm<Eigen::Infinity>());
  // A state of another problem is refused.
  LoadPathState wrong = states[1];
  wrong.u.resize(3);
  EXPECT_THROW(problem.solve(o, {}, &wrong), std::invalid_argument);
}

TEST(LargeDeformation, StVenantKirchhoffPastItsForcePeakIsReportedNotDiverged) {
  // SVK compressed homogeneously has the nominal stress P11 = E λ1 (λ1² − 1)/2
  // (S = E E11 with the lateral stretch free), extremal at λ1 = 1/√3; and
  // its energy stays finite as det F → 0, so past the peak the minimiser
  // runs into inverted cells. Pressed to λ1 = 0.5 (t = 1), both loops must
  // end with a report (no exception, no accepted inverted state) after
  // reproducing the closed form on the load steps before the instability.
  const CompressedCube cube;
  LargeDeformationProblem problem(cube.hierarchy, 1, {{1, StVenantKirchhoffMaterial{1.0, 0.3}}}, cube.bcs,
                                  VectorExpression());
  problem.set_obstacle(make_plane_obstacle({0, 0, 1}, {0, 0, -1}), {"back"}, RigidMotion{{0, 0, -0.5}});
  LargeDeformationOptions o;
  o.load_steps = 10;
  o.max_outer = 30;
  o.max_halvings = 2;
  for (OuterLoop outer : {OuterLoop::trust_region, OuterLoop::newton}) {
    SCOPED_TRACE(outer == OuterLoop::newton ? "newton" : "trust-region");
    o.outer = outer;
    const LargeDeformationResult r = problem.solve(o);
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.reason.find("failed after 2 halvings"), std::string::npos) << r.reason;
    ASSERT_GE(r.steps.size(), 7u) << r.reason;  // up to λ1 = 0.65 at least
    for (const auto& s : r.steps) {
      const double l1 = 1.0 - 0.5 * s.load;
      EXPECT_NEAR(s.contact_force[2], 0.5 * l1 * (l1 * l1 - 1.0), 1e-7) << "load " << s.load;
    }
    for (const auto& h : r.history)
      if (h.accepted) EXPECT_TRUE(std::isfinite(h.energy));
    EXPECT_TRUE(std::isfinite(problem.energy(r.u, r.steps.back().load)));
    std::printf("svk, %s: %zu load steps to t = %.4f (lambda1 = %.4f), %zu outer iterations; %s\n",
                outer == OuterLoop::newton ? "newton" : "trust-region", r.steps.size(), r.steps.back().load,
                1.0 - 0.5 * r.steps.back().load, r.history.size(), r.reason.c_str());
  }
}

TEST(LargeDeformation, SecantPredictorSavesOuterIterationsNotAccuracy) {
  const CompressedCube cube;
  const LargeDeformationProblem problem = cube.problem(0.5);
  LargeDeformationOptions o;
  o.load_steps = 8;
  int outer[2] = {0, 0};
  LargeDeformationResult r[2];
  for (int k = 0; k < 2; ++k) {
    o.predictor = k == 0;
    r[k] = problem.solve(o);
    ASSERT_TRUE(r[k].converged) << r[k].reason;
    for (const auto& s : r[k].steps) outer[k] += s.outer_iterations;
  }
  EXPECT_LT((r[0].u - r[1].u).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT(outer[0], outer[1]);
  std::printf("outer iterations: %d with the secant predictor, %d without\n", outer[0], outer[1]);
}

// The rotation by `angle` about the unit axis a (Rodrigues).
grid::Point rotated(const grid::Point& v, const grid::Point& a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), ad = a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
  return {v[0] * c + (a[1] * v[2] - a[2] * v[1]) * s + a[0] * ad * (1 - c),
          v[1] * c + (a[2] * v[0] - a[0] * v[2]) * s + a[1] * ad * (1 - c),
          v[2] * c + (a[0] * v[1] - a[1] * v[0]) * s + a[2] * ad * (1 - c)};
}

TEST(LargeDeformation, ARotatedCopyGivesTheSameEnergyAndRotatedDisplacements) {
  // Objectivity: a neo-Hooke cube clamped at z = 0, indented by a sphere
  // that moves down and swings about an axis (translation and rotation of
  // the obstacle), and the same problem rotated as a whole by Q (mesh,
  // obstacle, its motion). The nodal frames and the ∞-norm trust region
  // are not rotation invariant, so the two loops take different paths:
  // only their solutions must agree.
  const grid::Point qa{0.48, -0.6, 0.64};  // a unit axis
  const double qangle = 1.1;
  auto Q = [&](const grid::Point& v) { return rotated(v, qa, qangle); };
  std::vector<BoundaryCondition> bcs(1);
  bcs[0].boundary = "front";
  bcs[0].kind = BoundaryCondition::Kind::dirichlet;
  for (int a = 0; a < 3; ++a) bcs[0].value[a] = Expression(0.0);
  const std::map<int, HyperelasticMaterial> materials{{1, NeoHookeMaterial{1.0, 0.3}}};
  const grid::Point centre{0.4, 0.5, 2.0}, pivot{0.5, 0.5, 3.0};
  RigidMotion motion;
  motion.translation = {0.0, 0.0, -0.12};
  motion.axis = {0.0, 1.0, 0.0};
  motion.angle = 0.08;
  motion.centre = pivot;
  RigidMotion qmotion = motion;
  qmotion.translation = Q(motion.translation);
  qmotion.axis = Q(motion.axis);
  qmotion.centre = Q(pivot);
  grid::Mesh base = test::structured_mesh(CellType::hex8, 2, 0.3);
  grid::Mesh turned = base;
  for (auto& p : turned.nodes) p = Q(p);
  const grid::GridHierarchy h0(std::move(base), 1), h1(std::move(turned), 1);
  LargeDeformationProblem p0(h0, 1, materials, bcs, VectorExpression());
  LargeDeformationProblem p1(h1, 1, materials, bcs, VectorExpression());
  p0.set_obstacle(make_sphere_obstacle(centre, 1.0), {"back"}, motion);
  p1.set_obstacle(make_sphere_obstacle(Q(centre), 1.0), {"back"}, qmotion);
  LargeDeformationOptions o;
  o.load_steps = 3;
  o.tolerance = 1e-12;
  const LargeDeformationResult r0 = p0.solve(o), r1 = p1.solve(o);
  ASSERT_TRUE(r0.converged) << r0.reason;
  ASSERT_TRUE(r1.converged) << r1.reason;
  EXPECT_GT(r0.steps.back().active_nodes, 0);
  const double e0 = p0.energy(r0.u, 1.0), e1 = p1.energy(r1.u, 1.0);
  EXPECT_NEAR(e1, e0, 1e-10 * std::abs(e0));
  double worst = 0.0;
  for (int p = 0; p < p0.mesh().n_nodes(); ++p) {
    const grid::Point u0{r0.u[3 * p], r0.u[3 * p + 1], r0.u[3 * p + 2]}, qu0 = Q(u0);
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(r1.u[3 * p + i] - qu0[i]));
  }
  EXPECT_LT(worst, 1e-8);
  std::printf("objectivity: energy %.15e vs %.15e, displacement difference %.2e, %d active nodes\n", e0, e1, worst,
              r0.steps.back().active_nodes);
}

// The neo-Hooke unit cube (hex8, level 1) clamped at z = 0 ("front"), its top ("back") free for contact.
struct ClampedCube {
  grid::GridHierarchy hierarchy{test::structured_mesh(CellType::hex8, 2), 1};
  std::map<int, HyperelasticMaterial> materials{{1, NeoHookeMaterial{1.0, 0.3}}};
  LargeDeformationProblem problem() const {
    std::vector<BoundaryCondition> bcs(1);
    bcs[0].boundary = "front";
    bcs[0].kind = BoundaryCondition::Kind::dirichlet;
    for (int a = 0; a < 3; ++a) bcs[0].value[a] = Expression(0.0);
    return LargeDeformationProblem(hierarchy, 1, materials, bcs, VectorExpression());
  }
};

// The inside of a ball as the body's room: the rigid material is outside
// |x − c| = R, d(x) = R − |x − c|. Its wall is concave towards the body, so
// the tangent-plane linearisation of the outer loop is not conservative: a
// step that satisfies it penetrates by about |δ_t|²/(2R).
class CavityObstacle final : public Obstacle {
 public:
  CavityObstacle(grid::Point c, double r) : c_(c), r_(r) {}
  double distance(const grid::Point& x) const override { return r_ - norm(x); }
  grid::Point gradient(const grid::Point& x) const override {
    const double n = norm(x);
    return {-(x[0] - c_[0]) / n, -(x[1] - c_[1]) / n, -(x[2] - c_[2]) / n};
  }
  std::string describe() const override { return "spherical cavity"; }

 private:
  double norm(const grid::Point& x) const { return std::hypot(x[0] - c_[0], x[1] - c_[1], x[2] - c_[2]); }
  grid::Point c_;
  double r_;
};

TEST(LargeDeformation, TheFilterTakesPenetratingStepsAgainstAConcaveObstacle) {
  // A neo-Hooke cube clamped at z = 0 whose top is pressed down by the
  // roof of a spherical cavity (R = 2, 0.2 above the top's centre, moving
  // down by 0.2; at 0.3 the symmetric state is unstable: the column
  // shears sideways along the roof): the corners touch first and the top
  // slides outwards along the curved roof. Trial states that satisfy the linearised
  // constraint penetrate the roof; the filter accepts those that improve
  // the energy (the next linearisation repairs them), and the load steps
  // converge to a feasible state that Newton, with full steps, agrees with.
  const ClampedCube cube;
  const std::map<int, HyperelasticMaterial>& materials = cube.materials;
  LargeDeformationProblem problem = cube.problem();
  problem.set_obstacle(std::make_shared<CavityObstacle>(grid::Point{0.5, 0.5, -0.8}, 2.0), {"back"},
                       RigidMotion{{0.0, 0.0, -0.2}});
  LargeDeformationOptions o;
  o.load_steps = 3;
  const LargeDeformationResult r = problem.solve(o);
  ASSERT_TRUE(r.converged) << r.reason;
  int outer = 0, penetrating_accepted = 0, filtered = 0;
  for (const auto& s : r.steps) outer = std::max(outer, s.outer_iterations);
  for (const auto& hr : r.history) {
    penetrating_accepted += hr.accepted && hr.infeasibility > 1e-10;
    filtered += hr.note == "filter";
  }
  // Measured: 6 (and 12 in all, as Newton); with trials required to stay
  // outside and forced steps judged by ρ (the rule before the filter): 17.
  EXPECT_LE(outer, 8);
  EXPECT_GT(penetrating_accepted, 0);  // not every trial had to stay outside
  EXPECT_LE(r.steps.back().infeasibility, 1e-10);
  EXPECT_GT(r.steps.back().active_nodes, 4);
  o.outer = OuterLoop::newton;
  const LargeDeformationResult n = problem.solve(o);
  ASSERT_TRUE(n.converged) << n.reason;
  EXPECT_LT(relative_energy_difference(problem.mesh(), materials, r.u, n.u), 1e-8);
  std::printf(
      "concave obstacle: %zu outer iterations (at most %d per load step), %d accepted trials penetrating, %d "
      "rejected by the filter; Newton %zu; force %.8f vs %.8f\n",
      r.history.size(), outer, penetrating_accepted, filtered, n.history.size(), r.steps.back().contact_force[2],
      n.steps.back().contact_force[2]);
}

// The obstacle's curvature in the model (the Hessian of the Lagrangian):
// a cube clamped at z = 0 pressed by a ball that also slides sideways, so
// that the contact nodes slide over the curved surface. With the term the
// last outer steps of every load step converge quadratically; without it
// linearly (the model misses how the reaction turns as a node slides).
// Both reach the same state. Measured: 16 outer iterations against 35; the
// last step over the one before at most 1.8e-5 against 0.36.
TEST(LargeDeformation, TheObstacleCurvatureMakesTheLastStepsQuadratic) {
  const ClampedCube cube;
  const std::map<int, HyperelasticMaterial>& materials = cube.materials;
  LargeDeformationProblem problem = cube.problem();
  problem.set_obstacle(make_sphere_obstacle({0.5, 0.5, 1.6}, 0.6), {"back"}, RigidMotion{{0.15, 0.0, -0.12}});
  LargeDeformationOptions o;
  o.load_steps = 4;
  o.tolerance = 1e-12;
  // The largest ratio of the last accepted step to the one before it, over the load steps.
  auto worst_last_ratio = [](const LargeDeformationResult& r) {
    double worst = 0.0;
    for (std::size_t k = 1; k < r.history.size(); ++k) {
      const auto &a = r.history[k - 1], &b = r.history[k];
      const bool last_of_step = k + 1 == r.history.size() || r.history[k + 1].load_step != b.load_step;
      if (last_of_step && a.load_step == b.load_step && a.accepted && b.accepted && a.step_norm > 1e-9)
        worst = std::max(worst, b.step_norm / a.step_norm);
    }
    return worst;
  };
  const LargeDeformationResult with = problem.solve(o);
  o.obstacle_curvature = false;
  const LargeDeformationResult without = problem.solve(o);
  ASSERT_TRUE(with.converged) << with.reason;
  ASSERT_TRUE(without.converged) << without.reason;
  // (Without the term the loop ends at the round-off of E while still
  // converging linearly: about √1e-11 away in the energy norm; measured 5.9e-7.)
  EXPECT_LT(relative_energy_difference(problem.mesh(), materials, with.u, without.u), 2e-6);
  EXPECT_GT(with.steps.back().active_nodes, 2);
  std::printf(
      "curved obstacle: %zu outer iterations with its curvature (last step / the one before: at most %.2e), %zu "
      "without (%.2e)\n",
      with.history.size(), worst_last_ratio(with), without.history.size(), worst_last_ratio(without));
  EXPECT_LT(worst_last_ratio(with), 1e-2);
  EXPECT_LT(with.history.size() * 4, without.history.size() * 3);  // fewer by a quarter at least
}

// A search distance shorter than the obstacle's approach: the ball touches
// the cube's top at its centre and moves down by 0.12, so the contact patch
// grows to a radius of about √(2 · 0.6 · 0.12) ≈ 0.38, while search
// distance 0.02 constrains only the nodes within r ≈ 0.15 of the centre.
// The others pass into the ball: an error naming the load step at which
// they are found, not a converged run with the wrong force.
TEST(LargeDeformation, ContactNodesBeyondTheSearchDistanceThatPenetrateAreAnErrorWithTheLoadStep) {
  const ClampedCube cube;
  LargeDeformationProblem problem = cube.problem();
  problem.set_obstacle(make_sphere_obstacle({0.5, 0.5, 1.6}, 0.6), {"back"}, RigidMotion{{0.0, 0.0, -0.12}}, 0.02);
  LargeDeformationOptions o;
  o.load_steps = 4;
  try {
    problem.solve(o);
    FAIL() << "no error";
  } catch (const ProblemDataError& e) {
    EXPECT_EQ(e.part(), ProblemPart::obstacle);
    EXPECT_NE(e.message().find("load step "), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("lie inside the obstacle"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("search distance 0.02 from the obstacle"), std::string::npos) << e.message();
    std::printf("%s\n", e.message().c_str());
  }
}

// Monotone multigrid as the inner solver needs a proximal shift on the
// compressed cube (its coarse obstacles want positive diagonal blocks), and
// a shifted model converges linearly: its last steps predict decreases
// below E's round-off, where ρ is noise. Those steps are taken on the
// model's word ("round-off"), not rejected until the region collapses (the
// load step used to fail 1e-9 from the solution); the state is TNNMG's.
TEST(LargeDeformation, AShiftedModelBelowTheRoundOffOfTheEnergyStillConverges) {
  const CompressedCube cube;
  const LargeDeformationProblem problem = cube.problem(0.5);
  LargeDeformationOptions o;
  o.load_steps = 5;
  o.tolerance = 1e-10;
  const LargeDeformationResult tnnmg = problem.solve(o);
  o.inner_solver = "mmg";
  const LargeDeformationResult mmg = problem.solve(o);
  ASSERT_TRUE(tnnmg.converged) << tnnmg.reason;
  ASSERT_TRUE(mmg.converged) << mmg.reason;
  int shifted = 0, round_off = 0;
  for (const auto& h : mmg.history) shifted += h.shift > 0.0, round_off += h.note == "round-off";
  std::printf("inner mmg: %zu outer iterations, %d shifted models, %d steps taken below the round-off of E\n",
              mmg.history.size(), shifted, round_off);
  EXPECT_LT(relative_energy_difference(problem.mesh(), {{1, NeoHookeMaterial{1.0, 0.3}}}, mmg.u, tnnmg.u), 1e-8);
}

}  // namespace
}  // namespace cmg::contact
