// Two deformable bodies at large deformation (contact/deformed_mortar_pairs.hh
// inside contact/large_deformation.hh): the mortar coupling re-evaluated on
// the current configuration at every outer step.
//
// Asserted:
//  - the large-deformation patch test: two non-matching neo-Hooke blocks
//    (data/glued_blocks_3d.geo, 3 : 7 divisions, hexahedra and tetrahedra)
//    compressed across their contact interface to λ = 0.7 reproduce the
//    homogeneous state of the closed form to 1e-8 (nodal displacement, Cauchy
//    stress spread), with either side as slave, and the pair's force equals
//    the nominal stress times the interface area;
//  - glued: the same blocks tied, compressed and sheared, reproduce the
//    homogeneous state too (the reference-configuration tie);
//  - objectivity: a two-body problem (the upper block pushed down and
//    sideways onto the clamped lower one) and its rotated copy give the
//    same energy to 1e-10 and rotated displacements;
//  - the small-load limit: the two-cylinder Hertz problem (neo-Hooke) at
//    three small loads against the linear mortar solution of ContactProblem
//    on the same mesh: the relative difference halves with the load.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "contact/assembly.hh"
#include "contact/boundary_conditions.hh"
#include "contact/contact_problem.hh"
#include "contact/hyperelastic_energy.hh"
#include "contact/large_deformation.hh"
#include "contact/sparsity.hh"
#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"

namespace cmg::contact {
namespace {

const std::string kData = CONTACTMG_DATA_DIR;

grid::Mesh load(const std::string& file, std::map<std::string, double> parameters) {
  grid::MeshReadOptions options;
  options.parameters = std::move(parameters);
  return grid::load_mesh(kData + "/" + file, options).mesh;
}

BoundaryCondition dirichlet(const std::string& boundary, std::vector<std::pair<int, double>> values) {
  BoundaryCondition bc{boundary, BoundaryCondition::Kind::dirichlet, {}};
  for (const auto& [k, v] : values) bc.value[k] = Expression(v);
  return bc;
}

void print_history(const LargeDeformationResult& r) {
  for (const auto& h : r.history)
    std::printf("step %d t %.4f it %d radius %.3g shift %g rho %.3g E %.10g theta %.3g |d| %.3g inner %d %s %s\n",
                h.load_step, h.load, h.iteration, h.radius, h.shift, h.rho, h.energy, h.infeasibility, h.step_norm,
                h.inner_iterations, h.accepted ? "accepted" : "rejected", h.note.c_str());
}

/// The lateral stretch s and nominal stress P_yy of the homogeneous uniaxial
/// compression F = diag(s, λ, s) of compressible neo-Hooke (lateral faces
/// free): μ(s − 1/s) + λ_L ln J / s = 0, J = λ s².
std::pair<double, double> neo_hooke_compression(double lambda1, double young, double poisson) {
  const NeoHookeMaterial m{young, poisson};
  const double mu = m.mu(), lam = m.lambda();
  double s = 1.0;
  for (int it = 0; it < 50; ++it)
    s -= (mu * (s * s - 1.0) + lam * std::log(lambda1 * s * s)) / (2 * mu * s + 2 * lam / s);
  return {s, mu * (lambda1 - 1.0 / lambda1) + lam * std::log(lambda1 * s * s) / lambda1};
}

/// The largest difference of the cells' Cauchy stresses from their mean, over the largest mean component.
double stress_spread(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                     const solver::Vector& u) {
  const std::vector<Stress> s = cauchy_stress(mesh, materials, u);
  Stress mean{};
  for (const auto& c : s)
    for (int i = 0; i < 6; ++i) mean[i] += c[i] / s.size();
  double spread = 0.0, scale = 0.0;
  for (int i = 0; i < 6; ++i) scale = std::max(scale, std::abs(mean[i]));
  for (const auto& c : s)
    for (int i = 0; i < 6; ++i) spread = std::max(spread, std::abs(c[i] - mean[i]));
  return spread / scale;
}

// ---- Patch test ----------------------------------------------------------------------------------------------------

void expect_compression_patch(int recombine, bool upper_is_slave, double lambda1) {
  const std::string what = std::string(recombine ? "hex8" : "tet4") + (upper_is_slave ? ", upper" : ", lower") +
                           " block as slave, lambda " + std::to_string(lambda1);
  SCOPED_TRACE(what);

  const grid::GridHierarchy h(load("glued_blocks_3d.geo", {{"recombine", recombine}, {"N", 3}, {"M", 7}}), 0);
  // Rollers on x = 0, z = 0 and the bottom; the top moved down to y = λ.
  const std::vector<BoundaryCondition> bcs = {dirichlet("left", {{0, 0.0}}), dirichlet("front", {{2, 0.0}}),
                                              dirichlet("bottom", {{1, 0.0}}), dirichlet("top", {{1, lambda1 - 1.0}})};
  const std::map<int, HyperelasticMaterial> materials{{1, NeoHookeMaterial{1.0, 0.3}}, {2, NeoHookeMaterial{1.0, 0.3}}};
  LargeDeformationProblem p(h, 0, materials, bcs, VectorExpression());
  PairOptions pair = upper_is_slave ? PairOptions{"upper_interface", "lower_interface"}
                                    : PairOptions{"lower_interface", "upper_interface"};
  pair.mortar.boundary = transfer::SurfaceBoundary::remove;  // the rim nodes have roller data
  p.set_pairs({pair});
  LargeDeformationOptions o;
  o.load_steps = 4;
  const LargeDeformationResult r = p.solve(o);
  if (!r.converged) print_history(r);
  ASSERT_TRUE(r.converged) << r.reason;
  const auto [s, stress] = neo_hooke_compression(lambda1, 1.0, 0.3);
  const grid::Mesh& mesh = p.mesh();
  double worst = 0.0;
  for (int q = 0; q < mesh.n_nodes(); ++q) {
    const auto& x = mesh.nodes[q];
    const double exact[3] = {(s - 1.0) * x[0], (lambda1 - 1.0) * x[1], (s - 1.0) * x[2]};
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(r.u[3 * q + i] - exact[i]));
  }
  const double spread = stress_spread(mesh, materials, r.u);
  const LoadStepResult& last = r.steps.back();
  int outer = 0;
  for (const auto& step : r.steps) outer = std::max(outer, step.outer_iterations);
  std::printf(
      "patch test %s: nodal error %.2e, stress spread %.2e, force %.9f (nominal stress %.9f), %d touching, "
      "at most %d outer iterations per load step\n",
      what.c_str(), worst, spread, last.pair_force[0][1], stress, last.pair_touching[0], outer);
  EXPECT_LT(worst, 1e-8);
  EXPECT_LT(spread, 1e-8);
  // The master pushes the slave: the upper slave up (+y) against the compressive nominal stress on the unit area.
  EXPECT_NEAR(last.pair_force[0][1], (upper_is_slave ? -1.0 : 1.0) * stress, 1e-7);
  EXPECT_NEAR(last.pair_force[0][0], 0.0, 1e-8);
  EXPECT_GT(last.pair_touching[0], 0);
  EXPECT_LE(outer, 15);
}

// Tetrahedra to λ = 0.7. Hexahedra to λ = 0.8: towards 0.7 the homogeneous
// state of the hexahedral blocks becomes a saddle (the test below), and the
// trust-region loop rightly leaves it.
TEST(DeformedMortarPairs, CompressionPatchTestTetrahedraUpperSlave) { expect_compression_patch(0, true, 0.7); }
TEST(DeformedMortarPairs, CompressionPatchTestTetrahedraLowerSlave) { expect_compression_patch(0, false, 0.7); }
TEST(DeformedMortarPairs, CompressionPatchTestHexahedraUpperSlave) { expect_compression_patch(1, true, 0.8); }
TEST(DeformedMortarPairs, CompressionPatchTestHexahedraLowerSlave) { expect_compression_patch(1, false, 0.8); }

/// The smallest eigenvalue of the outer loop's model at the homogeneous
/// compression of the blocks: the Hessian of E in the pairs' coordinates
/// (TᵀHT, nodal frames) without the Dirichlet dofs and the constrained
/// normal dofs, i.e. on the directions the closed contact allows.
double smallest_model_eigenvalue(int recombine, int n_lower, int n_upper, bool upper_is_slave, double lambda1) {
  const grid::GridHierarchy h(load("glued_blocks_3d.geo", {{"recombine", recombine}, {"N", n_lower}, {"M", n_upper}}),
                              0);
  const grid::Mesh& mesh = h.finest();
  const std::vector<BoundaryCondition> bcs = {dirichlet("left", {{0, 0.0}}), dirichlet("front", {{2, 0.0}}),
                                              dirichlet("bottom", {{1, 0.0}}), dirichlet("top", {{1, lambda1 - 1.0}})};
  const std::map<int, HyperelasticMaterial> materials{{1, NeoHookeMaterial{1.0, 0.3}}, {2, NeoHookeMaterial{1.0, 0.3}}};
  const DirichletData dd = dirichlet_data(mesh, bcs, 3);
  PairOptions pair = upper_is_slave ? PairOptions{"upper_interface", "lower_interface"}
                                    : PairOptions{"lower_interface", "upper_interface"};
  pair.mortar.boundary = transfer::SurfaceBoundary::remove;
  const DeformedMortarPairs pairs(h, 0, {pair}, dd.fixed);
  const double s = neo_hooke_compression(lambda1, 1.0, 0.3).first;
  solver::Vector u(3 * mesh.n_nodes());
  for (int q = 0; q < mesh.n_nodes(); ++q) {
    const auto& x = mesh.nodes[q];
    u[3 * q] = (s - 1) * x[0], u[3 * q + 1] = (lambda1 - 1) * x[1], u[3 * q + 2] = (s - 1) * x[2];
  }
  solver::Matrix H = stiffness_pattern(mesh, 3);
  add_hyperelastic_hessian(mesh, materials, u, H);
  solver::Vector b = solver::Vector::Zero(u.size());
  const PairLinearisation l = pairs.linearise(u);
  EXPECT_LT(l.infeasibility, 1e-14);  // the homogeneous state closes the gap exactly
  pairs.transform(l, H, b, nullptr);
  std::vector<char> drop = dd.fixed;
  for (const auto& c : l.constraints[0].nodes()) drop[3 * c.node + c.component] = 1;
  std::vector<int> keep;
  for (long i = 0; i < u.size(); ++i)
    if (!drop[i]) keep.push_back(static_cast<int>(i));
  const Eigen::MatrixXd dense = Eigen::MatrixXd(H);
  Eigen::MatrixXd reduced(keep.size(), keep.size());
  for (std::size_t i = 0; i < keep.size(); ++i)
    for (std::size_t j = 0; j < keep.size(); ++j) reduced(i, j) = dense(keep[i], keep[j]);
  const Eigen::MatrixXd symmetric = 0.5 * (reduced + reduced.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(symmetric, Eigen::EigenvaluesOnly).eigenvalues()[0];
}

TEST(DeformedMortarPairs, CompressedHexahedralBlocksLoseStabilityNearSevenTenths) {
  // Two blocks in frictionless contact can wrinkle their interface together
  // (both surfaces moving alike along the normal: no gap opens); compression
  // softens that mode. On the 3 : 7 hexahedral blocks with the coarse side as
  // slave (4 constraints) it turns negative between λ = 0.75 and 0.7, with
  // the fine side as slave it stays positive; on 6 : 7 it reaches 0 at 0.7
  // with either side as slave. Tetrahedra (stiffer) stay stable.
  const double coarse_075 = smallest_model_eigenvalue(1, 3, 7, false, 0.75);
  const double coarse_070 = smallest_model_eigenvalue(1, 3, 7, false, 0.70);
  const double fine_070 = smallest_model_eigenvalue(1, 3, 7, true, 0.70);
  const double tet_070 = smallest_model_eigenvalue(0, 3, 7, false, 0.70);
  std::printf(
      "smallest eigenvalue of the model: hex8 3:7 coarse slave %.3e (0.75), %.3e (0.70); fine slave "
      "%.3e (0.70); tet4 coarse slave %.3e (0.70)\n",
      coarse_075, coarse_070, fine_070, tet_070);
  EXPECT_GT(coarse_075, 5e-4);
  EXPECT_LT(coarse_070, -5e-5);
  EXPECT_GT(fine_070, 3e-4);
  EXPECT_GT(tet_070, 5e-4);
}

// ---- Glued interface ------------------------------------------------------------------------------------------------

TEST(DeformedMortarPairs, GluedBlocksReproduceAHomogeneousLargeDeformation) {
  // u = (F − I) x on every outer face, F a large homogeneous deformation
  // (stretch, compression and shear, det F = 0.93): the exact solution of
  // every hyperelastic material, across the tied interface too (one
  // material in both blocks: with two, P·n would jump across it).
  const double G[3][3] = {{0.2, 0.1, 0.0}, {-0.05, -0.25, 0.1}, {0.05, 0.0, 0.15}};
  for (int recombine : {1, 0})
    for (bool upper_is_slave : {true, false}) {
      SCOPED_TRACE(std::string(recombine ? "hex8" : "tet4") + (upper_is_slave ? ", upper slave" : ", lower slave"));
      const grid::GridHierarchy h(load("glued_blocks_3d.geo", {{"recombine", recombine}, {"N", 3}, {"M", 7}}), 1);
      std::vector<BoundaryCondition> bcs;
      for (const char* face : {"left", "right", "bottom", "top", "front", "back"}) {
        BoundaryCondition bc{face, BoundaryCondition::Kind::dirichlet, {}};
        for (int i = 0; i < 3; ++i)
          bc.value[i] = Expression(fmt::format("{}*x + {}*y + {}*z", G[i][0], G[i][1], G[i][2]));
        bcs.push_back(bc);
      }
      const std::map<int, HyperelasticMaterial> materials{{1, NeoHookeMaterial{1.0, 0.3}},
                                                          {2, NeoHookeMaterial{1.0, 0.3}}};
      LargeDeformationProblem p(h, 1, materials, bcs, VectorExpression());
      PairOptions pair = upper_is_slave ? PairOptions{"upper_interface", "lower_interface", true}
                                        : PairOptions{"lower_interface", "upper_interface", true};
      pair.mortar.boundary = transfer::SurfaceBoundary::remove;
      p.set_pairs({pair});
      LargeDeformationOptions o;
      o.load_steps = 3;
      const LargeDeformationResult r = p.solve(o);
      if (!r.converged) print_history(r);
      ASSERT_TRUE(r.converged) << r.reason;
      double worst = 0.0;
      for (int q = 0; q < p.mesh().n_nodes(); ++q) {
        const auto& x = p.mesh().nodes[q];
        for (int i = 0; i < 3; ++i)
          worst = std::max(worst, std::abs(r.u[3 * q + i] - (G[i][0] * x[0] + G[i][1] * x[1] + G[i][2] * x[2])));
      }
      int outer = 0;
      for (const auto& step : r.steps) outer = std::max(outer, step.outer_iterations);
      std::printf("glued, %s %s slave: nodal error %.2e, at most %d outer iterations per load step\n",
                  recombine ? "hex8" : "tet4", upper_is_slave ? "upper" : "lower", worst, outer);
      EXPECT_LT(worst, 1e-8);
    }
}

// ---- Objectivity ----------------------------------------------------------------------------------------------------

grid::Point rotated(const grid::Point& v) {
  const grid::Point a{0.48, -0.6, 0.64};  // a unit axis
  const double angle = 1.1, c = std::cos(angle), s = std::sin(angle), ad = a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
  return {v[0] * c + (a[1] * v[2] - a[2] * v[1]) * s + a[0] * ad * (1 - c),
          v[1] * c + (a[2] * v[0] - a[0] * v[2]) * s + a[1] * ad * (1 - c),
          v[2] * c + (a[0] * v[1] - a[1] * v[0]) * s + a[2] * ad * (1 - c)};
}

TEST(DeformedMortarPairs, ARotatedCopyOfATwoBodyProblemGivesTheSameEnergy) {
  // The lower block clamped at its bottom, the upper block's top moved down
  // and sideways (it slides on the lower one without friction), and the same
  // problem rotated as a whole. The nodal frames and the ∞-norm trust region
  // are not rotation invariant: only the solutions must agree. Hexahedra:
  // the refinement of tetrahedra picks each octahedron's diagonal by length,
  // and the Kuhn meshes' ties fall differently once rotated (measured: the
  // tet4 copies converge to energies 3e-5 apart, each path-independently).
  const grid::Point move{0.08, -0.1, -0.04};
  grid::Mesh base = load("glued_blocks_3d.geo", {{"recombine", 1}, {"N", 3}, {"M", 5}});
  grid::Mesh turned = base;
  for (auto& x : turned.nodes) x = rotated(x);
  const grid::Point qmove = rotated(move);
  const grid::GridHierarchy h0(std::move(base), 0), h1(std::move(turned), 0);
  const std::map<int, HyperelasticMaterial> materials{{1, NeoHookeMaterial{1.0, 0.3}}, {2, NeoHookeMaterial{1.0, 0.3}}};
  auto solve = [&](const grid::GridHierarchy& h, const grid::Point& top) {
    const std::vector<BoundaryCondition> bcs = {dirichlet("bottom", {{0, 0.0}, {1, 0.0}, {2, 0.0}}),
                                                dirichlet("top", {{0, top[0]}, {1, top[1]}, {2, top[2]}})};
    LargeDeformationProblem p(h, 0, materials, bcs, VectorExpression());
    p.set_pairs({PairOptions{"upper_interface", "lower_interface"}});
    LargeDeformationOptions o;
    o.load_steps = 3;
    o.tolerance = 1e-12;
    LargeDeformationResult r = p.solve(o);
    if (!r.converged) print_history(r);
    EXPECT_TRUE(r.converged) << r.reason;
    return std::make_pair(p.energy(r.u, 1.0), r);
  };
  const auto [e0, r0] = solve(h0, move);
  const auto [e1, r1] = solve(h1, qmove);
  ASSERT_TRUE(r0.converged && r1.converged);
  EXPECT_GT(r0.steps.back().pair_touching[0], 0);
  EXPECT_NEAR(e1, e0, 1e-10 * std::abs(e0));
  double worst = 0.0, size = 0.0;
  for (long q = 0; q < r0.u.size() / 3; ++q) {
    const grid::Point u0{r0.u[3 * q], r0.u[3 * q + 1], r0.u[3 * q + 2]}, qu0 = rotated(u0);
    for (int i = 0; i < 3; ++i)
      worst = std::max(worst, std::abs(r1.u[3 * q + i] - qu0[i])), size = std::max(size, std::abs(qu0[i]));
  }
  const grid::Point f0 = rotated(r0.steps.back().pair_force[0]), f1 = r1.steps.back().pair_force[0];
  std::printf(
      "two-body objectivity: energy %.15e vs %.15e, displacement difference %.2e of %.3f, force (%.9f, "
      "%.9f, %.9f) vs (%.9f, %.9f, %.9f), %d touching\n",
      e0, e1, worst, size, f0[0], f0[1], f0[2], f1[0], f1[1], f1[2], r0.steps.back().pair_touching[0]);
  EXPECT_LT(worst, 1e-7 * size);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f1[i], f0[i], 1e-7);
}

// ---- Small-load limit -----------------------------------------------------------------------------------------------

TEST(DeformedMortarPairs, SmallLoadsApproachTheLinearMortarSolution) {
  // The two cylinders of data/hertz_two_cylinders.toml pressed together by
  // δ: neo-Hooke on the current configuration against linear elasticity
  // with the reference coupling (ContactProblem). Both differ by O(δ²), so
  // the relative difference must halve with δ.
  grid::MeshReadOptions options;
  grid::LoadedMesh loaded = grid::load_mesh(kData + "/hertz_two_cylinders.geo", options);
  const grid::GridHierarchy h(std::move(loaded.mesh), 1, loaded.projector.get());
  const int level = 1;
  const grid::Mesh& mesh = h.level(level);
  PairOptions pair{"upper_contact", "lower_contact"};
  pair.mortar.search_distance = 0.2;
  std::vector<double> differences;
  for (double delta : {0.016, 0.008, 0.004}) {
    const std::vector<BoundaryCondition> bcs = {dirichlet("upper_top", {{0, 0.0}, {1, -delta}}),
                                                dirichlet("lower_bottom", {{0, 0.0}, {1, 0.0}})};
    std::map<int, LinearElasticMaterial> linear;
    std::map<int, HyperelasticMaterial> neo_hooke;
    for (int id : {1, 2}) linear[id] = {1.0, 0.3}, neo_hooke[id] = NeoHookeMaterial{1.0, 0.3};
    ContactProblem lp(h, level, assemble_elasticity(mesh, linear, VectorExpression(), bcs));
    lp.add_pair(pair);
    ContactSolveOptions stop;
    stop.tolerance = 1e-13;
    stop.max_iterations = 300;
    const Solution ls = lp.solve("tnnmg", {}, stop);
    ASSERT_TRUE(ls.result.converged) << ls.result.reason;
    LargeDeformationProblem p(h, level, neo_hooke, bcs, VectorExpression());
    p.set_pairs({pair});
    LargeDeformationOptions o;
    o.load_steps = 1;
    o.tolerance = 1e-12;
    const LargeDeformationResult r = p.solve(o);
    if (!r.converged) print_history(r);
    ASSERT_TRUE(r.converged) << r.reason;
    differences.push_back((r.u - ls.u).lpNorm<Eigen::Infinity>() / ls.u.lpNorm<Eigen::Infinity>());
    std::printf("delta %.4f: relative difference %.3e (%d touching, %d outer iterations)\n", delta, differences.back(),
                r.steps.back().pair_touching[0], r.steps.back().outer_iterations);
  }
  for (std::size_t k = 1; k < differences.size(); ++k) {
    EXPECT_LT(differences[k], 0.65 * differences[k - 1]);
    EXPECT_GT(differences[k], 0.35 * differences[k - 1]);
  }
}

// ---- Bad input ----------------------------------------------------------------------------------------------------

TEST(DeformedMortarPairs, BodiesPlacedIntoEachOtherAreAnErrorWithDepthAndPlace) {
  grid::Mesh mesh = load("glued_blocks_3d.geo", {{"recombine", 1}, {"N", 3}, {"M", 5}});
  // The upper block (material 2) moved down by 0.03 into the lower one.
  std::vector<char> upper(mesh.nodes.size(), 0);
  const int npc = grid::nodes_per_cell(mesh.cell_type);
  for (std::size_t c = 0; c < mesh.cell_material.size(); ++c)
    if (mesh.cell_material[c] == 2)
      for (int a = 0; a < npc; ++a) upper[mesh.cells[c * npc + a]] = 1;
  for (std::size_t q = 0; q < mesh.nodes.size(); ++q)
    if (upper[q]) mesh.nodes[q][1] -= 0.03;
  const grid::GridHierarchy h(std::move(mesh), 0);
  LargeDeformationProblem p(h, 0, {{1, NeoHookeMaterial{1.0, 0.3}}, {2, NeoHookeMaterial{1.0, 0.3}}},
                            {dirichlet("bottom", {{0, 0.0}, {1, 0.0}, {2, 0.0}})}, VectorExpression());
  std::string message;
  try {
    p.set_pairs({PairOptions{"upper_interface", "lower_interface"}});
  } catch (const ProblemDataError& e) {
    message = e.what();
    EXPECT_EQ(e.part(), ProblemPart::pair);
    EXPECT_EQ(e.index(), 0);
  }
  std::printf("%s\n", message.c_str());
  EXPECT_NE(message.find("overlap in the initial configuration by up to 0.03"), std::string::npos) << message;
  EXPECT_NE(message.find("slave node"), std::string::npos) << message;
  // Allowed, the first load step pushes them apart.
  p.set_pairs({PairOptions{"upper_interface", "lower_interface"}}, true);
}

/// The 3 : 5 hexahedral blocks (level 0), the lower one clamped at its
/// bottom, the upper one's top pressed down by 0.03 and moved by 0.3 along x:
/// the upper block slides over the lower one's edge x = 1.
struct SlidingBlocks {
  grid::GridHierarchy hierarchy{load("glued_blocks_3d.geo", {{"recombine", 1}, {"N", 3}, {"M", 5}}), 0};
  LargeDeformationProblem problem{
      hierarchy,
      0,
      {{1, NeoHookeMaterial{1.0, 0.3}}, {2, NeoHookeMaterial{1.0, 0.3}}},
      {dirichlet("bottom", {{0, 0.0}, {1, 0.0}, {2, 0.0}}), dirichlet("top", {{0, 0.3}, {1, -0.03}, {2, 0.0}})},
      VectorExpression()};
  SlidingBlocks() { problem.set_pairs({PairOptions{"upper_interface", "lower_interface"}}); }
};

TEST(DeformedMortarPairs, SlaveNodesSlidingOffTheMasterAreReportedWithTheStep) {
  // The upper block pressed lightly and slid by 0.3 along x over the lower
  // one: its leading rows pass the lower block's edge x = 1 one by one and
  // lose their constraint; each such load step says so.
  const SlidingBlocks blocks;
  const LargeDeformationProblem& p = blocks.problem;
  LargeDeformationOptions o;
  o.load_steps = 4;
  const LargeDeformationResult r = p.solve(o);
  if (!r.converged) print_history(r);
  ASSERT_TRUE(r.converged) << r.reason;
  int reported = 0;
  for (const auto& s : r.steps) {
    for (const auto& w : s.warnings) std::printf("load %.3f: %s\n", s.load, w.c_str());
    reported += static_cast<int>(s.warnings.size());
    if (!s.warnings.empty()) {
      EXPECT_NE(s.warnings[0].find("pair 0 (upper_interface / lower_interface)"), std::string::npos);
      EXPECT_NE(s.warnings[0].find("have left its search distance"), std::string::npos);
    }
  }
  EXPECT_GT(reported, 0);
  EXPECT_GT(r.steps.back().pair_touching[0], 0);
}

// ---- The competitor --------------------------------------------------------------------------------------------

TEST(DeformedMortarPairs, TrustRegionTnnmgAndNewtonPdasReachTheSameSlidingState) {
  // The slide of SlaveNodesSlidingOffTheMasterAreReportedWithTheStep by the
  // trust-region loop around TNNMG and by load-stepped semi-smooth Newton
  // (the full step, pdas-cholmod inside): the same states, and the same
  // number of outer iterations per load step, since both iterate on the
  // same frozen-coupling model.
  const SlidingBlocks blocks;
  const LargeDeformationProblem& p = blocks.problem;
  LargeDeformationOptions tr, newton;
  tr.load_steps = newton.load_steps = 4;
  tr.tolerance = newton.tolerance = 1e-12;
  newton.outer = OuterLoop::newton;
  newton.inner_solver = "pdas-cholmod";
  const LargeDeformationResult a = p.solve(tr), b = p.solve(newton);
  ASSERT_TRUE(a.converged) << a.reason;
  ASSERT_TRUE(b.converged) << b.reason;
  const double difference = (a.u - b.u).lpNorm<Eigen::Infinity>() / a.u.lpNorm<Eigen::Infinity>();
  std::printf("trust region / TNNMG against Newton / pdas-cholmod: relative difference %.2e; outer iterations",
              difference);
  for (std::size_t k = 0; k < a.steps.size() && k < b.steps.size(); ++k)
    std::printf(" %d/%d", a.steps[k].outer_iterations, b.steps[k].outer_iterations);
  std::printf("\n");
  EXPECT_LT(difference, 1e-8);
  EXPECT_NEAR(p.energy(a.u, 1.0), p.energy(b.u, 1.0), 1e-12 * std::abs(p.energy(a.u, 1.0)));
}

// ---- The multiplier Hessian ------------------------------------------------------------------------------------

TEST(DeformedMortarPairs, TheMultiplierHessianReachesTheSameSlidingStateInFewerOuterIterations) {
  // The slide above with −Σ λ_p ∇²g̃_p in the outer model
  // (LargeDeformationOptions::pair_curvature): the same state, and fewer
  // outer iterations, because the model now knows how the constraint turns
  // as the upper block's slave surface stretches and slides.
  const SlidingBlocks blocks;
  const LargeDeformationProblem& p = blocks.problem;
  LargeDeformationOptions plain, curved;
  plain.load_steps = curved.load_steps = 4;
  plain.tolerance = curved.tolerance = 1e-12;
  curved.pair_curvature = true;
  const LargeDeformationResult a = p.solve(plain), b = p.solve(curved);
  if (!b.converged) print_history(b);
  ASSERT_TRUE(a.converged) << a.reason;
  ASSERT_TRUE(b.converged) << b.reason;
  int outer_a = 0, outer_b = 0, with_curvature = 0;
  for (const auto& s : a.steps) outer_a += s.outer_iterations;
  for (const auto& s : b.steps) outer_b += s.outer_iterations;
  for (const auto& h : b.history) with_curvature += h.pair_curvature;
  const double difference = (a.u - b.u).lpNorm<Eigen::Infinity>() / a.u.lpNorm<Eigen::Infinity>();
  std::printf(
      "multiplier Hessian: relative difference %.2e, outer iterations %d against %d (%d of %d models with it)\n",
      difference, outer_b, outer_a, with_curvature, static_cast<int>(b.history.size()));
  EXPECT_LT(difference, 1e-8);
  EXPECT_NEAR(p.energy(a.u, 1.0), p.energy(b.u, 1.0), 1e-9 * std::abs(p.energy(a.u, 1.0)));  // measured 1.4e-10
  EXPECT_LT(outer_b, outer_a);                                                               // measured 16 against 35
  EXPECT_GT(with_curvature, 0);
}

}  // namespace
}  // namespace cmg::contact
