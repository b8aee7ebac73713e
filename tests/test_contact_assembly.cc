// contact/: sparsity pattern, element matrices, kernels, patch tests,
// Dirichlet elimination and its energy offset, loads, stresses, expressions.
#include <gtest/gtest.h>

#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "contact/assembly.hh"
#include "contact/expression.hh"
#include "contact/material.hh"
#include "contact/postprocess.hh"
#include "contact/rigid_modes.hh"
#include "contact/sparsity.hh"
#include "contact/stiffness.hh"
#include "grid/reference_element.hh"
#include "test_contact_meshes.hh"

namespace cmg::contact {
namespace {

using grid::CellType;
using Kind = BoundaryCondition::Kind;
const CellType all_types[] = {CellType::tri3, CellType::quad4, CellType::tet4, CellType::hex8};

solver::Vector solve(const solver::Matrix& A, const solver::Vector& b) {
  Eigen::SparseMatrix<double> Ac = A;
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt(Ac);
  EXPECT_EQ(llt.info(), Eigen::Success);
  return llt.solve(b);
}

std::map<int, LinearElasticMaterial> steel() { return {{1, {200.0, 0.3}}}; }

grid::Mesh single_cell(CellType type) {
  grid::Mesh m;
  m.cell_type = type;
  m.dim = grid::cell_dimension(type);
  const int nn = grid::nodes_per_cell(type);
  for (int k = 0; k < nn; ++k) m.nodes.push_back(grid::reference_node(grid::shape_of(type), k));
  for (int k = 0; k < nn; ++k) m.cells.push_back(k);
  m.cell_material = {1};
  return m;
}

TEST(ContactSparsity, PatternEqualsTripletPattern) {
  for (CellType t : all_types)
    for (int bs : {1, grid::cell_dimension(t)}) {
      const grid::Mesh m = test::structured_mesh(t, 3, 0.2);
      const int npc = grid::nodes_per_cell(t);
      std::vector<Eigen::Triplet<double>> trip;
      for (int c = 0; c < m.n_cells(); ++c)
        for (int a = 0; a < npc; ++a)
          for (int b = 0; b < npc; ++b)
            for (int i = 0; i < bs; ++i)
              for (int j = 0; j < bs; ++j)
                trip.emplace_back(bs * m.cell_node(c, a) + i, bs * m.cell_node(c, b) + j, 1.0);
      solver::Matrix T(m.n_nodes() * bs, m.n_nodes() * bs);
      T.setFromTriplets(trip.begin(), trip.end());
      const solver::Matrix P = stiffness_pattern(m, bs);
      ASSERT_TRUE(P.isCompressed());
      ASSERT_EQ(P.rows(), T.rows());
      ASSERT_EQ(P.nonZeros(), T.nonZeros()) << grid::name(t) << " bs " << bs;
      for (int i = 0; i <= P.rows(); ++i) ASSERT_EQ(P.outerIndexPtr()[i], T.outerIndexPtr()[i]);
      for (int k = 0; k < P.nonZeros(); ++k) {
        ASSERT_EQ(P.innerIndexPtr()[k], T.innerIndexPtr()[k]);
        ASSERT_EQ(P.valuePtr()[k], 0.0);
      }
    }
}

TEST(ContactStiffness, ReferenceTriangleByHand) {
  const grid::Mesh m = single_cell(CellType::tri3);
  const LinearSystem lap = assemble_laplace(m, {{1, 1.0}}, 0.0, {});
  const double K[3][3] = {{1.0, -0.5, -0.5}, {-0.5, 0.5, 0.0}, {-0.5, 0.0, 0.5}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(lap.A.coeff(a, b), K[a][b], 1e-15);

  // Gradients (-1,-1), (1,0), (0,1), area 1/2:
  // K_(a,i),(b,j) = ½(λ g_ai g_bj + μ g_aj g_bi + μ δ_ij g_a·g_b).
  const LinearElasticMaterial mat{10.0, 0.25};
  const double l = mat.lambda(), mu = mat.mu();
  const LinearSystem el = assemble_elasticity(m, {{1, mat}}, {}, {});
  EXPECT_NEAR(el.A.coeff(0, 0), 0.5 * (l + 3 * mu), 1e-13);  // node 0 x,x
  EXPECT_NEAR(el.A.coeff(2, 2), 0.5 * (l + 2 * mu), 1e-13);  // node 1 x,x
  EXPECT_NEAR(el.A.coeff(3, 3), 0.5 * mu, 1e-13);            // node 1 y,y
  EXPECT_NEAR(el.A.coeff(2, 5), 0.5 * l, 1e-13);             // node 1 x, node 2 y
  EXPECT_NEAR(el.A.coeff(3, 4), 0.5 * mu, 1e-13);            // node 1 y, node 2 x
  EXPECT_NEAR(el.A.coeff(0, 1), 0.5 * (l + mu), 1e-13);      // node 0 x, node 0 y
}

TEST(ContactStiffness, ReferenceTetAndSquareByHand) {
  const LinearElasticMaterial mat{3.0, 0.2};
  const double l = mat.lambda(), mu = mat.mu();
  const grid::Mesh tet = single_cell(CellType::tet4);
  const LinearSystem el = assemble_elasticity(tet, {{1, mat}}, {}, {});
  EXPECT_NEAR(el.A.coeff(0, 0), (l + 4 * mu) / 6, 1e-14);  // g0 = (-1,-1,-1)
  EXPECT_NEAR(el.A.coeff(3, 3), (l + 2 * mu) / 6, 1e-14);  // node 1 x,x
  EXPECT_NEAR(el.A.coeff(3, 7), l / 6, 1e-14);             // node 1 x, node 2 y
  EXPECT_NEAR(el.A.coeff(4, 6), mu / 6, 1e-14);            // node 1 y, node 2 x
  EXPECT_NEAR(el.A.coeff(3, 9), 0.0, 1e-14);               // node 1 x, node 3 x
  const LinearSystem lap = assemble_laplace(tet, {{1, 2.0}}, 0.0, {});
  EXPECT_NEAR(lap.A.coeff(0, 0), 2.0 * 3.0 / 6, 1e-15);
  EXPECT_NEAR(lap.A.coeff(1, 2), 0.0, 1e-15);

  // Q1 on [-1,1]^2 (= on any square): (1/6)[4 -1 -2 -1] circulant.
  const LinearSystem q = assemble_laplace(single_cell(CellType::quad4), {{1, 1.0}}, 0.0, {});
  const double row[4] = {4, -1, -2, -1};
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) EXPECT_NEAR(q.A.coeff(a, b), row[(b - a + 4) % 4] / 6, 1e-15);
}

TEST(ContactStiffness, RigidMotionsAreInTheKernel) {
  for (CellType t : all_types) {
    const grid::Mesh m = test::structured_mesh(t, 3, 0.3);
    const LinearSystem el = assemble_elasticity(m, steel(), {}, {});
    const Eigen::MatrixXd R = rigid_modes(m, m.dim);
    const Eigen::MatrixXd AR = el.A * R;
    EXPECT_LT(AR.norm(), 1e-12 * 200.0 * R.norm()) << grid::name(t);
    // ...and nothing else is: A restricted to a fixed face is nonsingular,
    // checked indirectly by the stiffness being positive on a random vector.
    Eigen::VectorXd x = Eigen::VectorXd::Random(el.A.rows());
    x -= R * (R.transpose() * R).ldlt().solve(R.transpose() * x);
    EXPECT_GT(x.dot(el.A * x), 1e-6 * x.squaredNorm());
    const LinearSystem lap = assemble_laplace(m, {{1, 1.5}}, 0.0, {});
    EXPECT_LT((lap.A * Eigen::VectorXd::Ones(m.n_nodes())).norm(), 1e-13) << grid::name(t);
  }
}

TEST(ContactStiffness, MaterialInterfaceMatchesFastKernel) {
  // The element matrix from the energy interface (∂²W/∂H², the path of later
  // hyperelastic materials) equals the specialised kernel.
  const LinearElasticMaterial mat{7.0, 0.35};
  const grid::Mesh m = test::structured_mesh(CellType::tet4, 1, 0.0);
  grid::Mesh one = m;
  one.cells.resize(4);
  one.cell_material = {1};
  one.facets.clear(), one.facet_tag.clear();
  const LinearSystem el = assemble_elasticity(one, {{1, mat}}, {}, {});
  // Gradients of the tet's P1 functions by solving for the affine map.
  Eigen::Matrix4d V;
  for (int a = 0; a < 4; ++a)
    V.row(a) << 1, one.nodes[one.cells[a]][0], one.nodes[one.cells[a]][1], one.nodes[one.cells[a]][2];
  const Eigen::Matrix4d C = V.inverse();  // column a: coefficients of N_a
  const double vol = std::abs(V.determinant()) / 6;
  const Tangent T = mat.second_derivative(Tensor::Zero());
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
          double s = 0;
          for (int j = 0; j < 3; ++j)
            for (int q = 0; q < 3; ++q) s += T(3 * i + j, 3 * k + q) * C(1 + j, a) * C(1 + q, b);
          EXPECT_NEAR(el.A.coeff(3 * one.cells[a] + i, 3 * one.cells[b] + k), vol * s, 1e-12);
        }
}

TEST(ContactMaterial, DerivativesAreConsistent) {
  const LinearElasticMaterial mat{5.0, 0.3};
  EXPECT_NEAR(mat.lambda(), 5.0 * 0.3 / (1.3 * 0.4), 1e-14);
  EXPECT_NEAR(mat.mu(), 5.0 / 2.6, 1e-14);
  Tensor H = Tensor::Random();
  const double h = 1e-6;
  const Tensor P = mat.first_derivative(H);
  const Tangent C = mat.second_derivative(H);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Tensor Hp = H, Hm = H;
      Hp(i, j) += h, Hm(i, j) -= h;
      EXPECT_NEAR((mat.energy_density(Hp) - mat.energy_density(Hm)) / (2 * h), P(i, j), 1e-7);
      const Tensor dP = (mat.first_derivative(Hp) - mat.first_derivative(Hm)) / (2 * h);
      for (int k = 0; k < 3; ++k)
        for (int q = 0; q < 3; ++q) EXPECT_NEAR(dP(k, q), C(3 * k + q, 3 * i + j), 1e-7);
    }
}

// Linear displacement u = B x + c with Dirichlet data on the whole boundary:
// reproduced exactly at every node, also on distorted quads and hexes.
TEST(ContactPatchTest, LinearDisplacementIsExact) {
  const double B[3][3] = {{0.1, -0.2, 0.05}, {0.3, 0.02, -0.1}, {-0.05, 0.15, 0.2}};
  const double c[3] = {0.01, -0.02, 0.03};
  for (CellType t : all_types) {
    const grid::Mesh m = test::structured_mesh(t, 4, 0.4);
    const int d = m.dim;
    std::vector<BoundaryCondition> bcs;
    for (const auto& name : test::all_boundaries(d)) {
      BoundaryCondition bc{name, Kind::dirichlet, {}};
      for (int i = 0; i < d; ++i) {
        std::string e = std::to_string(c[i]);
        const char* xyz[3] = {"x", "y", "z"};
        for (int j = 0; j < d; ++j) e += "+(" + std::to_string(B[i][j]) + ")*" + xyz[j];
        bc.value[i] = Expression(e);
      }
      bcs.push_back(bc);
    }
    const LinearSystem s = assemble_elasticity(m, steel(), {}, bcs);
    const solver::Vector u = solve(s.A, s.b);
    double err = 0;
    for (int n = 0; n < m.n_nodes(); ++n)
      for (int i = 0; i < d; ++i) {
        double ex = c[i];
        for (int j = 0; j < d; ++j) ex += B[i][j] * m.nodes[n][j];
        err = std::max(err, std::abs(u[d * n + i] - ex));
      }
    EXPECT_LT(err, 1e-11) << grid::name(t);

    // The stress of that state is constant: σ = λ tr ε I + 2μ ε.
    const std::vector<Stress> sf = cell_stress(m, steel(), u);
    const LinearElasticMaterial mat = steel().at(1);
    Tensor H = Tensor::Zero();
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < d; ++j) H(i, j) = B[i][j];
    const Tensor sig = mat.first_derivative(H);
    const Stress expect = {sig(0, 0), sig(1, 1), sig(2, 2), sig(1, 2), sig(0, 2), sig(0, 1)};
    for (int cell = 0; cell < m.n_cells(); cell += 7)
      for (int k = 0; k < 6; ++k) EXPECT_NEAR(sf[cell][k], expect[k], 1e-8) << grid::name(t);
    if (d == 2) {
      EXPECT_NEAR(sig(2, 2), mat.lambda() * (B[0][0] + B[1][1]), 1e-12);
    }
  }
}

TEST(ContactPatchTest, LaplaceLinearIsExact) {
  for (CellType t : all_types) {
    const grid::Mesh m = test::structured_mesh(t, 4, 0.4);
    std::vector<BoundaryCondition> bcs;
    for (const auto& name : test::all_boundaries(m.dim))
      bcs.push_back({name, Kind::dirichlet, {Expression("1 + 2*x - 3*y + 0.5*z"), {}, {}}});
    const LinearSystem s = assemble_laplace(m, {{1, 3.0}}, 0.0, bcs);
    const solver::Vector u = solve(s.A, s.b);
    for (int n = 0; n < m.n_nodes(); ++n) {
      const auto& p = m.nodes[n];
      EXPECT_NEAR(u[n], 1 + 2 * p[0] - 3 * p[1] + 0.5 * p[2], 1e-12) << grid::name(t);
    }
  }
}

TEST(ContactDirichlet, EliminationIsSymmetricAndEnergyOffsetExact) {
  for (CellType t : all_types) {
    const grid::Mesh m = test::structured_mesh(t, 3, 0.3);
    const int d = m.dim;
    const VectorExpression f{Expression("1+x*y"), Expression(-2.0), Expression("z")};
    std::vector<BoundaryCondition> bcs = {
        {"left", Kind::dirichlet, {Expression("0.1*y"), Expression(0.2), {}}},
        {"bottom", Kind::dirichlet, {std::nullopt, Expression("0.05*x"), std::nullopt}},
        {"right", Kind::neumann, {Expression(1.0), Expression("y"), {}}}};
    if (d == 3) bcs[0].value[2] = Expression(0.0);
    VectorExpression f2 = f;
    if (d == 2) f2[2] = 0.0;
    const LinearSystem s = assemble_elasticity(m, steel(), f2, bcs);
    EXPECT_EQ((solver::Matrix(s.A.transpose()) - s.A).norm(), 0.0);
    // Unconstrained K and f from the same assembly without Dirichlet data.
    std::vector<BoundaryCondition> neumann_only = {bcs[2]};
    const LinearSystem free = assemble_elasticity(m, steel(), f2, neumann_only);
    solver::Vector x = solver::Vector::Random(s.A.rows());
    for (int i = 0; i < x.size(); ++i)
      if (s.fixed[i]) x[i] = s.dirichlet_values[i];
    const double physical = 0.5 * x.dot(free.A * x) - free.b.dot(x);
    EXPECT_NEAR(potential_energy(s, x), physical, 1e-10 * std::abs(physical)) << grid::name(t);
    // Fixed rows are identity rows.
    for (int i = 0; i < s.A.rows(); ++i)
      if (s.fixed[i]) {
        EXPECT_EQ(s.A.coeff(i, i), 1.0);
        EXPECT_EQ(s.A.row(i).norm(), 1.0);
        EXPECT_EQ(s.b[i], s.dirichlet_values[i]);
      }
    // Strain energy of a random field equals ½xᵀKx.
    EXPECT_NEAR(strain_energy(m, steel(), x), 0.5 * x.dot(free.A * x), 1e-10 * x.dot(free.A * x));
  }
}

// A boundary moved rigidly: every component fixed at R(x − c) + c + T − x
// (t = 1), the later condition winning on shared nodes, the source of each
// fixed dof recorded; bad combinations refused by name.
TEST(ContactDirichlet, ARigidMotionFixesEveryComponentAtTheMovedPoint) {
  const grid::Mesh m = test::structured_mesh(CellType::hex8, 2);
  RigidMotion motion;
  motion.angle = M_PI / 2;
  motion.axis = {0, 0, 1};
  motion.centre = {0.5, 0.5, 0};
  motion.path = {{0.5, 0, 0, -0.1}, {1.0, 0.3, 0, -0.1}};
  BoundaryCondition top{"back", Kind::dirichlet, {}};  // z = 1
  top.motion = motion;
  const std::vector<BoundaryCondition> bcs = {top, {"left", Kind::dirichlet, {Expression(0.0), {}, {}}}};
  const DirichletData d = dirichlet_data(m, bcs, 3);
  int moved = 0;
  for (int p = 0; p < m.n_nodes(); ++p) {
    const auto& x = m.nodes[p];
    if (std::abs(x[2] - 1.0) > 1e-12) continue;
    // (x, y) turned a quarter about (0.5, 0.5): (1 − y, x); then T(1) = (0.3, 0, −0.1).
    const double expect[3] = {1.0 - x[1] + 0.3 - x[0], x[0] - x[1], -0.1};
    for (int c = 0; c < 3; ++c) {
      const int i = 3 * p + c;
      ASSERT_TRUE(d.fixed[i]);
      if (x[0] == 0.0 && c == 0) {  // the later condition ("left", x = 0) wins on shared nodes
        EXPECT_EQ(d.values[i], 0.0);
        EXPECT_EQ(d.source[i], 1);
        continue;
      }
      EXPECT_NEAR(d.values[i], expect[c], 1e-14);
      EXPECT_EQ(d.source[i], 0);
    }
    ++moved;
  }
  EXPECT_EQ(moved, 9);
  EXPECT_NEAR(rigid_displacement(motion, {1, 0, 1}, 0.25, 2), -0.05, 1e-15);  // half way down, not yet turned far
  BoundaryCondition both = top;
  both.value[0] = Expression(0.0);
  EXPECT_THROW(dirichlet_data(m, {both}, 3), std::runtime_error);
  EXPECT_THROW(dirichlet_data(test::structured_mesh(CellType::quad4, 2), {top}, 1), std::runtime_error);
}

TEST(ContactLoads, TotalsOfConstantLoads) {
  for (CellType t : all_types) {
    const grid::Mesh m = test::structured_mesh(t, 3, 0.3);
    const int d = m.dim;
    // Body force (1, 2, 3) on the unit cube/square and traction (0.5, -1, 2) on "right".
    const VectorExpression f = d == 3 ? VectorExpression{1.0, 2.0, 3.0} : VectorExpression{1.0, 2.0};
    BoundaryCondition tr{"right", Kind::neumann, {Expression(0.5), Expression(-1.0), {}}};
    if (d == 3) tr.value[2] = Expression("2");
    const LinearSystem s = assemble_elasticity(m, steel(), f, {tr});
    const double expected[3] = {1.5, 1.0, 5.0};
    for (int i = 0; i < d; ++i) {
      double sum = 0;
      for (int n = 0; n < m.n_nodes(); ++n) sum += s.b[d * n + i];
      EXPECT_NEAR(sum, expected[i], 1e-12) << grid::name(t) << " component " << i;
    }
    // Variable source: ∫ x y dx = 1/4 on the unit square/cube.
    const LinearSystem lap = assemble_laplace(m, {{1, 1.0}}, Expression("x*y"), {});
    // (quadrature of degree 3 per variable is not exact on distorted hexes)
    EXPECT_NEAR(lap.b.sum(), 0.25, t == CellType::hex8 ? 1e-8 : 1e-12) << grid::name(t);
  }
}

TEST(ContactRigidModes, CountsFixedModes) {
  const grid::Mesh m2 = test::structured_mesh(CellType::quad4, 3);
  const grid::Mesh m3 = test::structured_mesh(CellType::hex8, 3);
  auto fixed = [](const grid::Mesh& m, const std::vector<std::string>& boundaries, std::array<bool, 3> comps) {
    std::vector<BoundaryCondition> bcs;
    for (const auto& b : boundaries) {
      BoundaryCondition bc{b, Kind::dirichlet, {}};
      for (int c = 0; c < m.dim; ++c)
        if (comps[c]) bc.value[c] = Expression(0.0);
      bcs.push_back(bc);
    }
    return dirichlet_data(m, bcs, m.dim).fixed;
  };
  EXPECT_EQ(n_fixed_rigid_modes(m2, fixed(m2, {"left"}, {true, true, true}), 2), 3);
  EXPECT_EQ(n_fixed_rigid_modes(m2, fixed(m2, {"left"}, {true, false, false}), 2), 2);
  EXPECT_EQ(n_fixed_rigid_modes(m2, fixed(m2, {"left", "bottom"}, {true, false, false}), 2), 2);
  std::vector<BoundaryCondition> lx_by = {{"left", Kind::dirichlet, {Expression(0.0), std::nullopt, std::nullopt}},
                                          {"bottom", Kind::dirichlet, {std::nullopt, Expression(0.0), std::nullopt}}};
  EXPECT_EQ(n_fixed_rigid_modes(m2, dirichlet_data(m2, lx_by, 2).fixed, 2), 3);
  EXPECT_EQ(n_fixed_rigid_modes(m3, fixed(m3, {"front"}, {true, true, true}), 3), 6);
  EXPECT_EQ(n_fixed_rigid_modes(m3, fixed(m3, {"front"}, {false, false, true}), 3), 3);
  EXPECT_EQ(n_fixed_rigid_modes(m3, fixed(m3, {}, {true, true, true}), 3), 0);
  // One edge fixed (nodes on a line): rotation about it stays free.
  solver::DofMask edge(3 * m3.n_nodes(), 0);
  for (int n = 0; n < m3.n_nodes(); ++n)
    if (m3.nodes[n][0] == 0.0 && m3.nodes[n][1] == 0.0)
      for (int c = 0; c < 3; ++c) edge[3 * n + c] = 1;
  EXPECT_EQ(n_fixed_rigid_modes(m3, edge, 3), 5);
  EXPECT_NO_THROW(check_rigid_modes_fixed(m3, fixed(m3, {"front"}, {true, true, true}), 3));
}

TEST(ContactPostprocess, VonMises) {
  EXPECT_NEAR(von_mises({3.0, 0, 0, 0, 0, 0}), 3.0, 1e-15);                   // uniaxial
  EXPECT_NEAR(von_mises({0, 0, 0, 0, 0, 2.0}), 2.0 * std::sqrt(3.0), 1e-15);  // pure shear
  EXPECT_NEAR(von_mises({5.0, 5.0, 5.0, 0, 0, 0}), 0.0, 1e-15);               // hydrostatic
  EXPECT_STREQ(stress_component_names()[3], "yz");
}

TEST(ContactExpression, ConstantsFormulasCopies) {
  const Expression a(2.5);
  EXPECT_TRUE(a.is_constant());
  EXPECT_EQ(a(1, 2, 3), 2.5);
  const Expression b("2*pi");
  EXPECT_TRUE(b.is_constant());  // folded: no variables
  EXPECT_NEAR(b(0, 0, 0), 2 * M_PI, 1e-15);
  const Expression c("sin(x) + y*z + t");
  EXPECT_FALSE(c.is_constant());
  EXPECT_TRUE(c.depends_on_time());
  EXPECT_NEAR(c(0.5, 2, 3), std::sin(0.5) + 6, 1e-15);
  EXPECT_NEAR(c(0.5, 2, 3, 1.0), std::sin(0.5) + 7, 1e-15);
  Expression d = c;  // independent parser
  Expression e("x");
  e = d;
  EXPECT_NEAR(d(1, 1, 1) + e(0, 0, 0), std::sin(1.0) + 1, 1e-15);
  const VectorExpression v{Expression("x"), 3.0};
  EXPECT_EQ(v(4, 0, 0)[0], 4.0);
  EXPECT_EQ(v(4, 0, 0)[2], 0.0);
  EXPECT_FALSE(v.is_zero());
  EXPECT_TRUE(VectorExpression{}.is_zero());
}

}  // namespace
}  // namespace cmg::contact

namespace cmg::contact {
namespace {

// Data that evaluate to NaN or inf are refused where they are evaluated,
// with the expression and the place (they would spread through the solution).
TEST(ContactLoads, NonFiniteDataNameTheExpression) {
  const grid::Mesh m = test::structured_mesh(grid::CellType::tri3, 2);
  const std::map<int, LinearElasticMaterial> mat{{1, {1.0, 0.3}}};
  BoundaryCondition left{"left", BoundaryCondition::Kind::dirichlet, {Expression(0.0), Expression(0.0), std::nullopt}};
  auto message = [&](const VectorExpression& f, const std::vector<BoundaryCondition>& bcs) {
    try {
      assemble_elasticity(m, mat, f, bcs);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(VectorExpression{Expression(0.0), Expression("1/0")}, {left}).find("'1/0' is inf"),
            std::string::npos);
  BoundaryCondition nan_value = left;
  nan_value.value[0] = Expression("sqrt(x - 2)");
  EXPECT_NE(message({}, {nan_value}).find("Dirichlet data of 'left', component x: the expression 'sqrt(x - 2)'"),
            std::string::npos);
  BoundaryCondition traction{
      "right", BoundaryCondition::Kind::neumann, {Expression("log(0)"), std::nullopt, std::nullopt}};
  EXPECT_NE(message({}, {left, traction}).find("Neumann data of 'right'"), std::string::npos);
  EXPECT_EQ(message(VectorExpression{Expression(0.0), Expression("-1")}, {left}), "");
  // The scalar problem's datum is the source, without a component.
  BoundaryCondition zero{"left", BoundaryCondition::Kind::dirichlet, {Expression(0.0), std::nullopt, std::nullopt}};
  std::string scalar;
  try {
    assemble_laplace(m, {{1, 1.0}}, Expression("1/0"), {zero});
  } catch (const std::runtime_error& e) {
    scalar = e.what();
  }
  EXPECT_NE(scalar.find("the source: the expression '1/0' is inf"), std::string::npos) << scalar;
}

}  // namespace
}  // namespace cmg::contact
