// contact/signorini: the change of basis of a Signorini problem and the
// contact quantities read off a solution, on structured 2D (tri3) and 3D
// (tet4) unit squares/cubes pressed in −y onto rigid obstacles.
//
// Asserted: the rotation T is orthogonal with first axes the constraint
// normals; rotate_system, rotate_prolongation, to_local, to_global equal
// TᵀAT, Tᵀb, TᵀP, Tᵀx, Tx computed with Eigen sparse products; the bounds;
// an obstacle never touched gives the unconstrained (CHOLMOD) solution; an
// initially penetrating obstacle and Dirichlet/rotation conflicts throw with
// the place named; at the TNNMG solution the KKT conditions hold and the
// total contact force is the negative residual of the unrotated system.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "contact/contact_boundary.hh"
#include "grid/gmsh_reader.hh"
#include "solver/block_structure.hh"
#include "solver/box_loop.hh"
#include "solver/direct_solver.hh"
#include "solver/monotone_multigrid.hh"
#include "solver/tnnmg.hh"
#include "test_contact_meshes.hh"
#include "test_contact_pipeline.hh"

namespace cmg::contact {
namespace {

using grid::CellType;
using grid::Point;
using solver::Matrix;
using solver::Vector;
using Kind = BoundaryCondition::Kind;

#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

const std::map<int, LinearElasticMaterial> materials{{1, {1.0, 0.3}}};

// The boundary `name` fixed at the value (ux, uy, uz) (first d components).
BoundaryCondition clamp(const std::string& name, int d, Point value = {0, 0, 0}) {
  BoundaryCondition bc{name, Kind::dirichlet, {}};
  for (int k = 0; k < d; ++k) bc.value[k] = Expression(value[k]);
  return bc;
}

VectorExpression gravity(int d, double g) {
  return d == 2 ? VectorExpression{0.0, -g} : VectorExpression{0.0, -g, 0.0};
}

// A ball below the bottom face y = 0, its top at distance `gap` under the
// centre of the face: the normals at the bottom nodes are not coordinate
// axes except under the ball's centre.
std::unique_ptr<Obstacle> ball_below(int d, double gap, double radius = 1.9) {
  const double zc = d == 3 ? 0.5 : 0.0;
  return make_sphere_obstacle({0.5, -gap - radius, zc}, radius);
}

// T (x = T x̃) assembled from the frames, as an Eigen sparse matrix.
Matrix rotation_matrix(const SignoriniContact& c, long n_dofs) {
  const int d = c.block_size();
  std::vector<char> rotated(n_dofs / d, 0);
  std::vector<Eigen::Triplet<double>> t;
  for (const auto& n : c.nodes())
    if (n.rotated) {
      rotated[n.node] = 1;
      for (int r = 0; r < d; ++r)
        for (int k = 0; k < d; ++k) t.emplace_back(d * n.node + r, d * n.node + k, n.frame[3 * r + k]);
    }
  for (long i = 0; i < n_dofs / d; ++i)
    if (!rotated[i])
      for (int k = 0; k < d; ++k) t.emplace_back(d * i + k, d * i + k, 1.0);
  Matrix T(n_dofs, n_dofs);
  T.setFromTriplets(t.begin(), t.end());
  return T;
}

double max_abs(const Matrix& M) {
  double m = 0;
  for (int k = 0; k < M.outerSize(); ++k)
    for (Matrix::InnerIterator it(M, k); it; ++it) m = std::max(m, std::abs(it.value()));
  return m;
}

grid::Mesh unit_mesh(int d) { return test::structured_mesh(d == 2 ? CellType::tri3 : CellType::tet4, 4); }

class SignoriniDim : public ::testing::TestWithParam<int> {};

TEST_P(SignoriniDim, RotationIsOrthogonalAndMatchesSparseProducts) {
  const int d = GetParam();
  const grid::GridHierarchy h(unit_mesh(d), 1);
  const grid::Mesh& m = h.finest();
  const auto ball = ball_below(d, 0.05);
  const std::vector<BoundaryCondition> bcs{clamp("top", d)};
  LinearSystem s = assemble_elasticity(m, materials, gravity(d, 0.1), bcs);
  const SignoriniContact c(m, {"bottom"}, *ball, s.fixed, d);
  const long n = s.b.size();

  const BoundaryNodes bottom = boundary_nodes(m, {"bottom"});
  ASSERT_EQ(c.nodes().size(), bottom.nodes.size());  // nothing fixed on the bottom
  EXPECT_GT(c.n_rotated(), 0);
  EXPECT_LT(c.n_rotated(), static_cast<int>(c.nodes().size()));  // the node under the centre
  for (const auto& cn : c.nodes()) {
    const Point& x = m.nodes[cn.node];
    EXPECT_NEAR(x[1], 0.0, 1e-15);
    // n = −∇d/|∇d| points from the node into the ball, gap = distance.
    const Point centre{0.5, -1.95, d == 3 ? 0.5 : 0.0};
    Point v{centre[0] - x[0], centre[1] - x[1], centre[2] - x[2]};
    const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(cn.normal[k], v[k] / l, 1e-14);
    EXPECT_NEAR(cn.gap, l - 1.9, 1e-14);
    EXPECT_NEAR(cn.outer_normal[1], -1.0, 1e-14);
    if (!cn.rotated) {
      EXPECT_EQ(cn.component, 1);
      EXPECT_EQ(cn.sign, -1.0);
      continue;
    }
    for (int r = 0; r < d; ++r) EXPECT_NEAR(cn.frame[3 * r], cn.normal[r], 1e-15) << "first axis = n";
    Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
    for (int r = 0; r < d; ++r)
      for (int k = 0; k < d; ++k) Q(r, k) = cn.frame[3 * r + k];
    EXPECT_LT((Q.transpose() * Q - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(Q.determinant(), 1.0, 1e-14);
  }

  const Matrix T = rotation_matrix(c, n);
  Matrix I(n, n);
  I.setIdentity();
  EXPECT_LT(max_abs(Matrix(Matrix(T.transpose()) * T) - I), 1e-14);

  // TᵀAT and Tᵀb by Eigen products against the in-place rotation.
  const Matrix A0 = s.A;
  const Vector b0 = s.b;
  const Matrix Tt = T.transpose();
  const Matrix A_ref = Matrix(Tt * A0) * T;
  const Vector b_ref = Tt * b0;
  c.rotate_system(s.A, s.b);
  EXPECT_EQ(s.A.nonZeros(), A0.nonZeros());  // in place, same pattern
  EXPECT_LT(max_abs(Matrix(s.A - A_ref)), 1e-12 * max_abs(A0));
  EXPECT_LT((s.b - b_ref).cwiseAbs().maxCoeff(), 1e-12 * b0.cwiseAbs().maxCoeff());
  EXPECT_LT(max_abs(Matrix(s.A - Matrix(s.A.transpose()))), 1e-12 * max_abs(A0));

  // TᵀP for the finest prolongation.
  const Matrix P = solver::expand_blocks(h.prolongation(1), d);
  const Matrix P_ref = Tt * P;
  EXPECT_LT(max_abs(Matrix(c.rotate_prolongation(P) - P_ref)), 1e-14);

  // A matrix of another mesh (without the last contact node) is rejected.
  int last = 0;
  for (const auto& cn : c.nodes()) last = std::max(last, cn.node);
  Matrix A_small = A0.topLeftCorner(d * last, d * last);
  Vector b_small = b0.head(d * last);
  EXPECT_THROW(c.rotate_system(A_small, b_small), std::logic_error);

  // x̃ = Tᵀx, x = Tx̃.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Vector x(n);
  for (long i = 0; i < n; ++i) x[i] = u(rng);
  Vector y = x;
  c.to_local(y);
  EXPECT_LT((y - Tt * x).cwiseAbs().maxCoeff(), 1e-15);
  c.to_global(y);
  EXPECT_LT((y - x).cwiseAbs().maxCoeff(), 1e-15);
}

TEST_P(SignoriniDim, BoundsOfPlaneAndBallObstacles) {
  const int d = GetParam();
  const grid::Mesh m = unit_mesh(d);
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::string contact, clamped;
    std::unique_ptr<Obstacle> obstacle;
  };
  std::vector<Case> cases;
  cases.push_back({"bottom", "top", make_plane_obstacle({0, -0.05, 0}, {0, 1, 0})});  // n = −e_y
  cases.push_back({"top", "bottom", make_plane_obstacle({0, 1.05, 0}, {0, -1, 0})});  // n = +e_y
  cases.push_back({"bottom", "top", ball_below(d, 0.05)});                            // rotated
  for (const auto& cs : cases) {
    SCOPED_TRACE(cs.obstacle->describe());
    const LinearSystem s = assemble_elasticity(m, materials, {}, {clamp(cs.clamped, d, {0.01, -0.02, 0.03})});
    const SignoriniContact c(m, {cs.contact}, *cs.obstacle, s.fixed, d);
    Vector lo, hi;
    c.bounds(s.fixed, s.dirichlet_values, lo, hi);
    ASSERT_EQ(lo.size(), s.b.size());
    ASSERT_EQ(hi.size(), s.b.size());
    Vector lo_ref = Vector::Constant(s.b.size(), -inf), hi_ref = Vector::Constant(s.b.size(), inf);
    for (long i = 0; i < s.b.size(); ++i)
      if (s.fixed[i]) lo_ref[i] = hi_ref[i] = s.dirichlet_values[i];
    for (const auto& cn : c.nodes()) {
      const Point& x = m.nodes[cn.node];
      const double g = cs.obstacle->distance(x);
      EXPECT_DOUBLE_EQ(cn.gap, g);
      EXPECT_GE(g, 0.05 - 1e-15);
      const double gp = cn.gap;  // g / |∇d|, |∇d| = 1 up to round-off
      if (cn.rotated) {
        hi_ref[d * cn.node] = gp;
      } else if (cn.sign < 0) {
        lo_ref[d * cn.node + cn.component] = -gp;
      } else {
        hi_ref[d * cn.node + cn.component] = gp;
      }
    }
    for (long i = 0; i < s.b.size(); ++i) {
      EXPECT_EQ(lo[i], lo_ref[i]) << "dof " << i;
      EXPECT_EQ(hi[i], hi_ref[i]) << "dof " << i;
    }
    if (cs.contact == "top") {
      for (const auto& cn : c.nodes()) EXPECT_EQ(cn.sign, 1.0);
    }
  }
}

TEST_P(SignoriniDim, ObstacleNeverTouchedGivesUnconstrainedSolution) {
  const int d = GetParam();
  const grid::GridHierarchy h(unit_mesh(d), 1);
  const auto ball = ball_below(d, 0.3);
  const std::vector<BoundaryCondition> bcs{clamp("top", d, {0.002, -0.001, 0.001})};
  const VectorExpression f = gravity(d, 0.01);
  const auto lev = test::make_contact_level(h, 1, materials, f, bcs, {"bottom"}, *ball);
  ASSERT_GT(lev->contact->n_rotated(), 0);

  solver::TNNMG tn(*lev->problem, lev->P);
  Vector x = Vector::Zero(lev->n_dofs());
  solver::BoxLoopOptions o;
  o.loop.max_iterations = 50;
  o.loop.tolerance = 1e-13;
  const auto r = solve_box_loop(tn, *lev->problem, x, o);
  EXPECT_TRUE(r.converged) << r.reason;
  EXPECT_EQ(r.energy_increases, 0);
  EXPECT_EQ(lev->problem->count_active(x), 0);
  const Vector u = lev->global(x);

  const LinearSystem s = assemble_elasticity(h.finest(), materials, f, bcs);
  solver::DirectSolver chol;
  ASSERT_TRUE(chol.compute(s.A)) << chol.error();
  Vector u_ref;
  chol.solve(s.b, u_ref);
  const solver::EnergyNorm norm(s.A);
  EXPECT_LT(norm(u - u_ref), 1e-9 * norm(u_ref));
  EXPECT_LT((u - u_ref).cwiseAbs().maxCoeff(), 1e-9 * u_ref.cwiseAbs().maxCoeff());
  const ContactSummary sum = lev->summary(x);
  EXPECT_EQ(sum.n_active, 0);
  EXPECT_EQ(sum.max_pressure, 0.0);
}

TEST_P(SignoriniDim, InitialPenetrationThrowsWithDepthAndPlace) {
  const int d = GetParam();
  const grid::Mesh m = unit_mesh(d);
  const LinearSystem s = assemble_elasticity(m, materials, {}, {clamp("top", d)});
  // The ball reaches 0.05 above y = 0 under the centre of the bottom face.
  const auto ball = make_sphere_obstacle({0.5, -2.0, d == 3 ? 0.5 : 0.0}, 2.05);
  std::string msg;
  try {
    SignoriniContact(m, {"bottom"}, *ball, s.fixed, d);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  EXPECT_CONTAINS(msg, "penetrates");
  EXPECT_CONTAINS(msg, "deepest by 0.05 ");
  EXPECT_CONTAINS(msg, d == 3 ? "(0.5, 0, 0.5)" : "(0.5, 0, 0)");
  EXPECT_CONTAINS(msg, "sphere");

  SignoriniOptions allow;
  allow.allow_initial_penetration = true;
  const SignoriniContact c(m, {"bottom"}, *ball, s.fixed, d, allow);
  EXPECT_NEAR(c.max_penetration(), 0.05, 1e-12);
  // Plane penetrating everywhere along the bottom by 0.01.
  const auto plane = make_plane_obstacle({0, 0.01, 0}, {0, 1, 0});
  try {
    SignoriniContact(m, {"bottom"}, *plane, s.fixed, d);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_CONTAINS(e.what(), "deepest by 0.01 ");
  }
}

TEST_P(SignoriniDim, DirichletRotationConflictsAreNamed) {
  const int d = GetParam();
  const grid::Mesh m = unit_mesh(d);
  // x fixed on the left side: the bottom-left nodes get a rotated frame.
  BoundaryCondition left{"left", Kind::dirichlet, {}};
  left.value[0] = Expression(0.0);
  const LinearSystem s = assemble_elasticity(m, materials, {}, {clamp("top", d), left});
  const auto ball = ball_below(d, 0.05);
  try {
    SignoriniContact(m, {"bottom"}, *ball, s.fixed, d);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_CONTAINS(e.what(), "Dirichlet");
    EXPECT_CONTAINS(e.what(), "(0, 0, ");
  }
  // A symmetry plane x = 0 meeting a plane obstacle is allowed ...
  const auto plane = make_plane_obstacle({0, -0.05, 0}, {0, 1, 0});
  EXPECT_NO_THROW(SignoriniContact(m, {"bottom"}, *plane, s.fixed, d));
  // ... but not a fixed constrained component.
  BoundaryCondition bottom_y{"left", Kind::dirichlet, {}};
  bottom_y.value[1] = Expression(0.0);
  const LinearSystem s2 = assemble_elasticity(m, materials, {}, {clamp("top", d), bottom_y});
  try {
    SignoriniContact(m, {"bottom"}, *plane, s2.fixed, d);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_CONTAINS(e.what(), "constrained component y fixed");
  }
}

// The dual check: at the TNNMG solution λ = b̃ − Ãx̃ satisfies the KKT
// conditions of the Signorini problem.
TEST_P(SignoriniDim, KktConditionsAtTheTnnmgSolution) {
  const int d = GetParam();
  const grid::GridHierarchy h(unit_mesh(d), d == 2 ? 2 : 1);
  const auto ball = ball_below(d, 0.02);
  const std::vector<BoundaryCondition> bcs{clamp("top", d)};
  const VectorExpression f = gravity(d, 0.3);
  const int L = h.n_levels() - 1;
  const auto lev = test::make_contact_level(h, L, materials, f, bcs, {"bottom"}, *ball);

  solver::TNNMG tn(*lev->problem, lev->P);
  Vector x = Vector::Zero(lev->n_dofs());
  solver::BoxLoopOptions o;
  o.loop.max_iterations = 100;
  o.loop.tolerance = 1e-14;
  const auto res = solve_box_loop(tn, *lev->problem, x, o);
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_EQ(res.energy_increases, 0);
  EXPECT_EQ(lev->problem->infeasibility(x), 0.0);

  const Vector r = lev->residual(x);
  const double tol = 1e-9 * lev->system().rhs().cwiseAbs().maxCoeff();
  const auto& p = *lev->problem;
  std::vector<char> contact_dof(lev->n_dofs(), 0);
  for (const auto& cn : lev->contact->nodes()) contact_dof[d * cn.node + cn.component] = 1;
  for (long i = 0; i < lev->n_dofs(); ++i) {
    if (p.fixed()[i]) continue;
    if (!contact_dof[i]) {
      EXPECT_NEAR(r[i], 0.0, tol) << "free dof " << i;
    }
  }
  const ContactSummary sum = lev->summary(x);
  EXPECT_GE(sum.n_active, d == 2 ? 3 : 5);
  EXPECT_LT(sum.n_active, sum.n_contact_nodes);
  double max_mu = 0;
  for (std::size_t k = 0; k < lev->contact->nodes().size(); ++k) {
    const auto& cn = lev->contact->nodes()[k];
    const long dof = d * cn.node + cn.component;
    const double mu = cn.sign * r[dof];  // λ ≥ 0 pushes the body out of the obstacle
    max_mu = std::max(max_mu, mu);
    EXPECT_GE(mu, -tol) << "λ ≥ 0 at node " << cn.node;
    EXPECT_GE(sum.gap[k], 0.0) << "feasible at node " << cn.node;
    EXPECT_LE(std::abs(mu) * sum.gap[k], tol * 1e-2) << "complementarity at node " << cn.node;
    if (!sum.active[k]) {
      EXPECT_NEAR(mu, 0.0, tol);
    }
    // The tangential components of a rotated contact node are free.
    for (int j = 0; j < d; ++j)
      if (j != cn.component) {
        EXPECT_NEAR(r[d * cn.node + j], 0.0, tol);
      }
  }
  EXPECT_GT(max_mu, 1e3 * tol);

  // The total contact force on the body is −Σ (b − Au) over the contact
  // nodes of the unrotated system, and balances the load with the reaction
  // of the clamped top.
  const LinearSystem s0 = assemble_elasticity(h.finest(), materials, f, bcs);
  const Vector u = lev->global(x);
  const Vector r0 = s0.b - s0.A * u;
  Point force{0, 0, 0};
  for (const auto& cn : lev->contact->nodes())
    for (int k = 0; k < d; ++k) force[k] -= r0[d * cn.node + k];
  for (int k = 0; k < d; ++k) EXPECT_NEAR(sum.total_force[k], force[k], 1e-9 * std::abs(force[1]));
  EXPECT_GT(sum.total_force[1], 0.0);  // the ball pushes up
  EXPECT_GT(sum.max_pressure, 0.0);

  // Kornhuber's monotone multigrid (conservative obstacle restriction, the
  // prolongation being rotated) reaches the same solution.
  solver::TruncatedMonotoneMultigrid mmg(*lev->problem, lev->P);
  EXPECT_FALSE(mmg.monotone_restriction(L));
  Vector y = Vector::Zero(lev->n_dofs());
  o.loop.max_iterations = 3000;
  o.loop.relative_to_iterate = true;
  const auto rm = solve_box_loop(mmg, *lev->problem, y, o);
  EXPECT_EQ(rm.energy_increases, 0);
  const solver::EnergyNorm norm(lev->system().matrix());
  EXPECT_LT(norm(y - x), 1e-8 * norm(x)) << rm.iterations << " iterations: " << rm.reason;
  std::printf(
      "%dD ball: %ld dofs, %d of %d contact nodes active (%d rotated); TNNMG %d, TMMG %d "
      "iterations\n",
      d, lev->n_dofs(), sum.n_active, sum.n_contact_nodes, lev->contact->n_rotated(), res.iterations, rm.iterations);
}

TEST(SignoriniBoundary, AreasAndNormalsOnTheHalfDiscArc) {
  const grid::LoadedMesh lm = grid::load_mesh(std::string(CONTACTMG_DATA_DIR) + "/hertz_halfdisc.geo");
  const grid::Mesh& m = lm.mesh;
  const BoundaryNodes bn = boundary_nodes(m, {"contact"});
  double length = 0, h = 0;
  const int tag = m.boundary_names.at("contact");
  for (int f = 0; f < m.n_facets(); ++f) {
    if (m.facet_tag[f] != tag) continue;
    const auto &a = m.nodes[m.facet_node(f, 0)], &b = m.nodes[m.facet_node(f, 1)];
    const double l = std::hypot(b[0] - a[0], b[1] - a[1]);
    length += l;
    h = std::max(h, l);
  }
  double sum = 0;
  for (std::size_t i = 0; i < bn.nodes.size(); ++i) {
    sum += bn.area[i];
    const Point& x = m.nodes[bn.nodes[i]];
    EXPECT_NEAR(std::hypot(x[0], x[1] - 1.0), 1.0, 1e-12) << "node on the circle";
    // The averaged outer normal is the radial direction to O(h²) inside the arc.
    if (x[1] < 1.0 - 1e-9) {
      EXPECT_NEAR(bn.outer_normal[i][0], x[0], h * h);
      EXPECT_NEAR(bn.outer_normal[i][1], x[1] - 1.0, h * h);
    }
  }
  EXPECT_NEAR(sum, length, 1e-13);
  EXPECT_NEAR(sum, M_PI, h * h);
  // The lowest point is a node with outer normal (0, −1).
  bool found = false;
  for (std::size_t i = 0; i < bn.nodes.size(); ++i)
    if (std::hypot(m.nodes[bn.nodes[i]][0], m.nodes[bn.nodes[i]][1]) < 1e-14) {
      found = true;
      EXPECT_NEAR(bn.outer_normal[i][1], -1.0, 1e-6);
    }
  EXPECT_TRUE(found);
}

// The shipped contact meshes: physical names, a node at the point the mesh
// is graded towards, coarse enough for several refinements, boundary areas.
TEST(SignoriniBoundary, ContactMeshFiles) {
  struct File {
    std::string name;
    std::vector<std::string> boundaries;
    std::string contact;
    Point graded_to;
    double contact_area;
  };
  const File files[] = {{"hertz_halfdisc.geo", {"contact", "top"}, "contact", {0, 0, 0}, M_PI},
                        {"hertz_hemisphere.geo", {"contact", "top"}, "contact", {0, 0, 0}, 2 * M_PI},
                        {"indentation_block.geo", {"top", "bottom", "sides"}, "top", {0, 0, 1}, 4.0}};
  for (const auto& f : files) {
    SCOPED_TRACE(f.name);
    const grid::LoadedMesh lm = grid::load_mesh(std::string(CONTACTMG_DATA_DIR) + "/" + f.name);
    const grid::Mesh& m = lm.mesh;
    EXPECT_EQ(m.boundary_names.size(), f.boundaries.size());
    for (const auto& b : f.boundaries) EXPECT_EQ(m.boundary_names.count(b), 1u) << b;
    EXPECT_EQ(m.material_names.count("body"), 1u);
    EXPECT_GE(m.n_nodes(), 150);
    EXPECT_LE(m.n_nodes(), 5000);
    int at_point = 0;
    for (const auto& x : m.nodes)
      at_point += std::hypot(x[0] - f.graded_to[0], x[1] - f.graded_to[1], x[2] - f.graded_to[2]) < 1e-9;
    EXPECT_EQ(at_point, 1);
    const BoundaryNodes bn = boundary_nodes(m, {f.contact});
    double area = 0;
    for (double a : bn.area) area += a;
    EXPECT_NEAR(area, f.contact_area, 0.03 * f.contact_area);
  }
}

INSTANTIATE_TEST_SUITE_P(Dims, SignoriniDim, ::testing::Values(2, 3),
                         [](const auto& info) { return std::to_string(info.param) + "d"; });

}  // namespace
}  // namespace cmg::contact
