// Hyperelastic materials (St. Venant–Kirchhoff, neo-Hooke; contact/material.hh)
// and the assembly of J(u), ∇J(u), ∇²J(u) (contact/hyperelastic_energy.hh):
// derivatives against finite differences, the small-strain limit (the
// linear material's law and stiffness matrix), objectivity (rigid rotations
// cost nothing), plane strain in 2D, and inverted states (+∞ energy for
// neo-Hooke, the cell named).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "contact/hyperelastic_energy.hh"
#include "contact/material.hh"
#include "contact/sparsity.hh"
#include "contact/stiffness.hh"
#include "test_contact_meshes.hh"

namespace cmg::contact {
namespace {

using grid::CellType;

Tensor some_gradient(double scale, int dim = 3, unsigned seed = 3) {
  Tensor H;
  unsigned long s = seed * 2654435761ul + 1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      s = s * 6364136223846793005ul + 1442695040888963407ul;
      H(i, j) = (i < dim && j < dim) ? scale * (static_cast<double>((s >> 11) % 2000001) / 1e6 - 1.0) : 0.0;
    }
  return H;
}

Eigen::Matrix3d rotation(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(c, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

template <class M>
void expect_consistent_derivatives(const M& m, const Tensor& H, double h = 1e-6) {
  const Tensor P = m.first_derivative(H);
  const Tangent C = m.second_derivative(H);
  const double scale = std::max(1.0, C.cwiseAbs().maxCoeff());
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      Tensor Hp = H, Hm = H;
      Hp(k, l) += h, Hm(k, l) -= h;
      const double dW = (m.energy_density(Hp) - m.energy_density(Hm)) / (2 * h);
      EXPECT_NEAR(P(k, l), dW, 1e-7 * scale) << "P(" << k << "," << l << ")";
      const Tensor dP = (m.first_derivative(Hp) - m.first_derivative(Hm)) / (2 * h);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(C(3 * i + j, 3 * k + l), dP(i, j), 1e-6 * scale) << i << j << k << l;
    }
  EXPECT_LT((C - C.transpose()).cwiseAbs().maxCoeff(), 1e-12 * scale);  // a hyperelastic tangent is symmetric
}

TEST(HyperelasticMaterial, DerivativesMatchFiniteDifferences) {
  const StVenantKirchhoffMaterial svk{10.0, 0.3};
  const NeoHookeMaterial nh{10.0, 0.3};
  for (double scale : {0.05, 0.4}) {
    const Tensor H = some_gradient(scale);
    ASSERT_GT((Tensor::Identity() + H).determinant(), 0.2);
    expect_consistent_derivatives(svk, H);
    expect_consistent_derivatives(nh, H);
  }
}

// Distorted states near J → 0 (neo-Hooke's terms grow like 1/J and 1/J²):
// a shear plus a compression that brings det F down to 0.05 and 0.01, in
// 3D and in plane strain. The difference step scales with J, so that the
// difference quotients stay second-order accurate; tolerances as above,
// relative to the largest tangent entry.
TEST(HyperelasticMaterial, DerivativesMatchFiniteDifferencesNearZeroJ) {
  const StVenantKirchhoffMaterial svk{10.0, 0.3};
  const NeoHookeMaterial nh{10.0, 0.3};
  for (int dim : {2, 3})
    for (double J : {0.05, 0.01}) {
      SCOPED_TRACE("dim " + std::to_string(dim) + ", J " + std::to_string(J));
      Tensor H = 0.3 * some_gradient(1.0, dim, 7);
      Tensor F = Tensor::Identity() + H;
      // Scale the last in-plane row so that det F = J (F stays a deformation: J > 0).
      const int r = dim - 1;
      F.row(r) *= J / F.determinant();
      H = F - Tensor::Identity();
      ASSERT_NEAR(F.determinant(), J, 1e-12);
      expect_consistent_derivatives(svk, H, 1e-4 * J);
      expect_consistent_derivatives(nh, H, 1e-4 * J);
    }
}

// At H = 0 both agree with the linear material to second order: the same
// tangent, and W(tH)/t² → W_lin(H) with an O(t) error.
TEST(HyperelasticMaterial, SmallStrainLimitIsTheLinearMaterial) {
  const LinearElasticMaterial lin{7.0, 0.25};
  const HyperelasticMaterial models[] = {StVenantKirchhoffMaterial{7.0, 0.25}, NeoHookeMaterial{7.0, 0.25}};
  for (const auto& model : models) {
    std::visit(
        [&](const auto& m) {
          EXPECT_LT((m.second_derivative(Tensor::Zero()) - lin.second_derivative(Tensor::Zero())).cwiseAbs().maxCoeff(),
                    1e-12);
          EXPECT_NEAR(m.energy_density(Tensor::Zero()), 0.0, 1e-14);
          const Tensor H = some_gradient(1.0, 3, 5);
          double previous = 0.0;
          for (double t : {1e-3, 5e-4}) {
            const double err = std::abs(m.energy_density(t * H) / (t * t) - lin.energy_density(H));
            if (previous > 0.0) {
              EXPECT_NEAR(previous / err, 2.0, 0.2) << "first order in t";
            }
            previous = err;
          }
        },
        model);
  }
}

// Objective: W(QF) = W(F) for every rotation Q, so a rigid rotation of the
// reference state, F = Q, costs nothing and has no stress.
TEST(HyperelasticMaterial, ObjectiveUnderRotations) {
  const StVenantKirchhoffMaterial svk{3.0, 0.35};
  const NeoHookeMaterial nh{3.0, 0.35};
  const Eigen::Matrix3d Q = rotation(0.7, -1.1, 2.3);
  const Tensor F = Tensor::Identity() + some_gradient(0.3);
  const Tensor H = F - Tensor::Identity(), HQ = Q * F - Tensor::Identity(), HR = Q - Tensor::Identity();
  EXPECT_NEAR(svk.energy_density(HQ), svk.energy_density(H), 1e-12);
  EXPECT_NEAR(nh.energy_density(HQ), nh.energy_density(H), 1e-12);
  EXPECT_NEAR(svk.energy_density(HR), 0.0, 1e-13);
  EXPECT_NEAR(nh.energy_density(HR), 0.0, 1e-13);
  EXPECT_LT(svk.first_derivative(HR).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT(nh.first_derivative(HR).cwiseAbs().maxCoeff(), 1e-13);
  // The linear material is not objective: a finite rotation strains it.
  EXPECT_GT((LinearElasticMaterial{3.0, 0.35}.energy_density(HR)), 0.1);
}

TEST(HyperelasticMaterial, NeoHookeIsInfiniteWhenInverted) {
  const NeoHookeMaterial nh{1.0, 0.3};
  Tensor H = Tensor::Zero();
  H(0, 0) = -1.0;  // F = diag(0, 1, 1)
  EXPECT_EQ(nh.energy_density(H), std::numeric_limits<double>::infinity());
  H(0, 0) = -1.5;  // det F < 0
  EXPECT_EQ(nh.energy_density(H), std::numeric_limits<double>::infinity());
  // Compression towards J → 0 costs without bound.
  H(0, 0) = -0.999;
  EXPECT_GT(nh.energy_density(H), 10.0);
  EXPECT_EQ(model_name(make_material("neo-hooke", 1.0, 0.3)), "neo-hooke");
  EXPECT_EQ(model_name(make_material("svk", 1.0, 0.3)), "svk");
  EXPECT_THROW(make_material("mooney", 1.0, 0.3), std::invalid_argument);
  // λ < 0 (ν < 0) is a valid linear material but not a neo-Hooke one.
  EXPECT_NO_THROW((LinearElasticMaterial{1.0, -0.2}.validate("m")));
  try {
    NeoHookeMaterial{1.0, -0.2}.validate("rubber");
    ADD_FAILURE() << "no error for nu < 0";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("\"rubber\": Poisson ratio = -0.2 must be >= 0 for neo-Hooke"),
              std::string::npos)
        << e.what();
  }
}

// A smooth displacement field of size `scale` on the mesh nodes.
solver::Vector field(const grid::Mesh& m, double scale) {
  solver::Vector u(static_cast<long>(m.n_nodes()) * m.dim);
  for (int n = 0; n < m.n_nodes(); ++n) {
    const auto& p = m.nodes[n];
    const double x = p[0], y = p[1], z = p[2];
    const double v[3] = {std::sin(1.3 * x + 0.4 * y) + 0.3 * z * y, 0.5 * x * y - std::cos(z + 0.2 * x),
                         0.7 * x * z + 0.2 * y * y};
    for (int i = 0; i < m.dim; ++i) u[n * m.dim + i] = scale * v[i];
  }
  return u;
}

std::map<int, HyperelasticMaterial> one_material(const HyperelasticMaterial& m) { return {{1, m}}; }

// ∇J and ∇²J against central differences of J and ∇J along v at the state u.
void expect_mesh_derivatives(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& mats,
                             const solver::Vector& u, const solver::Vector& v, double h) {
  ASSERT_LT(hyperelastic_energy(mesh, mats, u).inverted_cell, 0);
  solver::Vector g;
  add_hyperelastic_gradient(mesh, mats, u, g);
  solver::Matrix H = stiffness_pattern(mesh, mesh.dim);
  add_hyperelastic_hessian(mesh, mats, u, H);
  const double dJ =
      (hyperelastic_energy(mesh, mats, u + h * v).energy - hyperelastic_energy(mesh, mats, u - h * v).energy) / (2 * h);
  EXPECT_NEAR(g.dot(v), dJ, 1e-6 * std::max(1.0, std::abs(dJ)));
  solver::Vector gp, gm;
  add_hyperelastic_gradient(mesh, mats, solver::Vector(u + h * v), gp);
  add_hyperelastic_gradient(mesh, mats, solver::Vector(u - h * v), gm);
  const solver::Vector dg = (gp - gm) / (2 * h);
  EXPECT_LT((H * v - dg).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, dg.cwiseAbs().maxCoeff()));
  const solver::Matrix Ht = H.transpose();
  EXPECT_EQ((H - Ht).norm(), 0.0);  // symmetric to the last bit
  // The fused pass gives the same numbers, bit for bit.
  solver::Vector g2;
  solver::Matrix H2 = stiffness_pattern(mesh, mesh.dim);
  add_hyperelastic_gradient_and_hessian(mesh, mats, u, g2, H2);
  EXPECT_EQ((g2 - g).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((H2 - H).norm(), 0.0);
}

const HyperelasticMaterial kModels[] = {HyperelasticMaterial(StVenantKirchhoffMaterial{5.0, 0.3}),
                                        HyperelasticMaterial(NeoHookeMaterial{5.0, 0.3})};

TEST(HyperelasticEnergy, GradientAndHessianMatchFiniteDifferences) {
  for (CellType t : {CellType::tri3, CellType::quad4, CellType::tet4, CellType::hex8}) {
    const grid::Mesh mesh = test::structured_mesh(t, 2, 0.3);
    for (const HyperelasticMaterial& material : kModels) {
      SCOPED_TRACE(std::string(grid::name(t)) + " " + model_name(material));
      expect_mesh_derivatives(mesh, one_material(material), field(mesh, 0.15), field(mesh, 1.0).reverse(), 1e-6);
    }
  }
}

// Near J → 0: every cell compressed to J ≈ 0.1 along the last axis, plus a
// smooth distortion; the difference step scaled down with J.
TEST(HyperelasticEnergy, GradientAndHessianMatchFiniteDifferencesNearZeroJ) {
  for (CellType t : {CellType::tri3, CellType::quad4, CellType::tet4, CellType::hex8}) {
    const grid::Mesh mesh = test::structured_mesh(t, 2, 0.3);
    solver::Vector u = field(mesh, 0.01);
    for (int n = 0; n < mesh.n_nodes(); ++n) u[n * mesh.dim + mesh.dim - 1] -= 0.9 * mesh.nodes[n][mesh.dim - 1];
    double min_J = 1e300;
    for (const HyperelasticMaterial& material : kModels) {
      SCOPED_TRACE(std::string(grid::name(t)) + " " + model_name(material));
      min_J = hyperelastic_energy(mesh, one_material(material), u).min_det;
      expect_mesh_derivatives(mesh, one_material(material), u, field(mesh, 1.0).reverse(), 1e-8);
    }
    EXPECT_LT(min_J, 0.12);
    EXPECT_GT(min_J, 0.0);
  }
}

// The Cauchy stress of a homogeneous neo-Hooke state F = diag(s, s, λ):
// σ = J⁻¹ P Fᵀ with P = μ(F − F⁻ᵀ) + λ ln J F⁻ᵀ, so σ_ii = (μ(F_ii² − 1) +
// λ ln J) / J; and for the linear material at a small strain, the
// small-strain stress to first order.
TEST(HyperelasticEnergy, CauchyStressOfAHomogeneousState) {
  for (CellType t : {CellType::tet4, CellType::hex8}) {
    SCOPED_TRACE(grid::name(t));
    const grid::Mesh mesh = test::structured_mesh(t, 2, 0.3);
    const NeoHookeMaterial nh{1.0, 0.3};
    const double s = 1.2, l = 0.5, J = s * s * l, mu = nh.mu(), lam = nh.lambda();
    solver::Vector u(3 * mesh.n_nodes());
    for (int p = 0; p < mesh.n_nodes(); ++p) {
      const auto& x = mesh.nodes[p];
      u[3 * p] = (s - 1) * x[0];
      u[3 * p + 1] = (s - 1) * x[1];
      u[3 * p + 2] = (l - 1) * x[2];
    }
    const auto sigma = cauchy_stress(mesh, one_material(nh), u);
    const double lateral = (mu * (s * s - 1) + lam * std::log(J)) / J,
                 axial = (mu * (l * l - 1) + lam * std::log(J)) / J;
    for (const Stress& c : sigma) {
      EXPECT_NEAR(c[0], lateral, 1e-12);
      EXPECT_NEAR(c[1], lateral, 1e-12);
      EXPECT_NEAR(c[2], axial, 1e-12);
      for (int k = 3; k < 6; ++k) EXPECT_NEAR(c[k], 0.0, 1e-12);
    }
    // Linear material, small strain: the small-strain stress to O(|∇u|²).
    const LinearElasticMaterial lin{1.0, 0.3};
    const solver::Vector v = field(mesh, 1e-6);
    const auto a = cauchy_stress(mesh, one_material(lin), v);
    const auto b = cell_stress(mesh, {{1, lin}}, v);
    double scale = 0.0, worst = 0.0;
    for (int c = 0; c < mesh.n_cells(); ++c)
      for (int k = 0; k < 6; ++k) scale = std::max(scale, std::abs(b[c][k]));
    for (int c = 0; c < mesh.n_cells(); ++c)
      for (int k = 0; k < 6; ++k) worst = std::max(worst, std::abs(a[c][k] - b[c][k]));
    if (t == CellType::tet4) EXPECT_LT(worst, 1e-4 * scale);  // one point: the same point as cell_stress
  }
}

// The linear material through the nonlinear assembly: the Hessian is the
// stiffness matrix, J(u) = ½uᵀKu and ∇J(u) = Ku.
TEST(HyperelasticEnergy, LinearMaterialGivesTheStiffnessMatrix) {
  for (CellType t : {CellType::tri3, CellType::hex8}) {
    const grid::Mesh mesh = test::structured_mesh(t, 3, 0.3);
    const LinearElasticMaterial lin{4.0, 0.2};
    solver::Matrix K = stiffness_pattern(mesh, mesh.dim), H = stiffness_pattern(mesh, mesh.dim);
    add_elasticity_stiffness(mesh, {{1, lin}}, K);
    const auto mats = one_material(lin);
    const solver::Vector u = field(mesh, 0.3);
    add_hyperelastic_hessian(mesh, mats, u, H);
    EXPECT_LT((H - K).cwiseAbs().sum(), 1e-11 * K.cwiseAbs().sum());
    EXPECT_NEAR(hyperelastic_energy(mesh, mats, u).energy, 0.5 * u.dot(K * u), 1e-12 * u.dot(K * u));
    solver::Vector g;
    add_hyperelastic_gradient(mesh, mats, u, g);
    EXPECT_LT((g - K * u).cwiseAbs().maxCoeff(), 1e-11 * (K * u).cwiseAbs().maxCoeff());
  }
}

// A rigid rotation of the whole body (u = (Q − I)x) has zero energy and
// zero gradient for the hyperelastic materials, and the energy of any state
// is unchanged when a rotation is composed with it (3D: any Q; 2D plane
// strain: rotations about z).
TEST(HyperelasticEnergy, ObjectiveOnTheMesh) {
  for (CellType t : {CellType::quad4, CellType::tet4}) {
    const grid::Mesh mesh = test::structured_mesh(t, 2, 0.3);
    const int d = mesh.dim;
    const Eigen::Matrix3d Q = d == 3 ? rotation(0.9, 0.4, -0.6) : rotation(1.2, 0.0, 0.0);
    const solver::Vector u = field(mesh, 0.2);
    solver::Vector rigid(u.size()), rotated(u.size());
    for (int n = 0; n < mesh.n_nodes(); ++n) {
      const Eigen::Vector3d x(mesh.nodes[n][0], mesh.nodes[n][1], mesh.nodes[n][2]);
      Eigen::Vector3d y = x;
      for (int i = 0; i < d; ++i) y[i] += u[n * d + i];
      const Eigen::Vector3d qx = Q * x, qy = Q * y;
      for (int i = 0; i < d; ++i) {
        rigid[n * d + i] = qx[i] - x[i];
        rotated[n * d + i] = qy[i] - x[i];
      }
    }
    for (const HyperelasticMaterial& material : {HyperelasticMaterial(StVenantKirchhoffMaterial{2.0, 0.3}),
                                                 HyperelasticMaterial(NeoHookeMaterial{2.0, 0.3})}) {
      SCOPED_TRACE(std::string(grid::name(t)) + " " + model_name(material));
      const auto mats = one_material(material);
      EXPECT_NEAR(hyperelastic_energy(mesh, mats, rigid).energy, 0.0, 1e-13);
      solver::Vector g;
      add_hyperelastic_gradient(mesh, mats, rigid, g);
      EXPECT_LT(g.cwiseAbs().maxCoeff(), 1e-13);
      const double J = hyperelastic_energy(mesh, mats, u).energy;
      EXPECT_NEAR(hyperelastic_energy(mesh, mats, rotated).energy, J, 1e-12 * J);
    }
  }
}

TEST(HyperelasticEnergy, InvertedCellIsNamed) {
  grid::Mesh mesh = test::structured_mesh(CellType::tri3, 2);
  const auto nh = one_material(NeoHookeMaterial{1.0, 0.3});
  const auto svk = one_material(StVenantKirchhoffMaterial{1.0, 0.3});
  // Push the centre node (1/2, 1/2) far to the right: the cells on its left
  // stretch, those on its right fold over.
  solver::Vector u = solver::Vector::Zero(2L * mesh.n_nodes());
  int centre = -1;
  for (int n = 0; n < mesh.n_nodes(); ++n)
    if (std::abs(mesh.nodes[n][0] - 0.5) < 1e-12 && std::abs(mesh.nodes[n][1] - 0.5) < 1e-12) centre = n;
  ASSERT_GE(centre, 0);
  u[2 * centre] = 0.9;
  const HyperelasticEvaluation e = hyperelastic_energy(mesh, nh, u);
  EXPECT_EQ(e.energy, std::numeric_limits<double>::infinity());
  ASSERT_GE(e.inverted_cell, 0);
  EXPECT_LT(e.min_det, 0.0);
  const HyperelasticEvaluation s = hyperelastic_energy(mesh, svk, u);
  EXPECT_TRUE(std::isfinite(s.energy));  // SVK is finite there, but the inversion is reported
  EXPECT_EQ(s.inverted_cell, e.inverted_cell);
  solver::Vector g;
  try {
    add_hyperelastic_gradient(mesh, nh, u, g);
    ADD_FAILURE() << "no error at an inverted state";
  } catch (const std::domain_error& err) {
    EXPECT_NE(std::string(err.what()).find("cell " + std::to_string(e.inverted_cell) + " is inverted"),
              std::string::npos)
        << err.what();
  }
  EXPECT_THROW(hyperelastic_energy(mesh, nh, solver::Vector::Zero(3)), std::invalid_argument);
  EXPECT_THROW(hyperelastic_energy(mesh, {{2, NeoHookeMaterial{1.0, 0.3}}}, u), std::runtime_error);
}

}  // namespace
}  // namespace cmg::contact
