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

#include "contact/large_deformation.hh"
#include "contact/obstacle.hh"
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
      problem.set_obstacle(make_plane_obstacle({0, 0, 1}, {0, 0, -1}), {"back"}, {0, 0, lambda1 - 1.0});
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

}  // namespace
}  // namespace cmg::contact
