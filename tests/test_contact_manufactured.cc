// contact/: convergence against manufactured smooth solutions (sums of plane
// waves, u = Σ a sin(k·x + φ)) for the Laplace equation and linear elasticity
// on tri3, quad4 (2D) and tet4, hex8 (3D), four levels each, solved directly
// with CHOLMOD. Data enter as muParser strings, so the expression path is
// tested too; one side carries the exact Neumann data, the others Dirichlet.
// Asserted: L2 order 2 and energy order 1 (±0.15) between every pair of levels.
#include <gtest/gtest.h>

#include <Eigen/CholmodSupport>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "contact/assembly.hh"
#include "contact/error_norms.hh"
#include "contact/rigid_modes.hh"
#include "test_contact_meshes.hh"

namespace cmg::contact {
namespace {

using grid::CellType;
using Kind = BoundaryCondition::Kind;

struct Wave {
  double a[3];  // amplitude (vector problems) or a[0] (scalar)
  double k[3];  // wave vector
  double phase;
};
const Wave waves[2] = {{{0.3, -0.2, 0.1}, {1.3, 0.7, -0.9}, 0.4}, {{0.1, 0.25, -0.15}, {-0.6, 1.9, 0.8}, 1.1}};

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << v << ")";
  return s.str();
}

// "k·x + φ" as text.
std::string argument(const Wave& w, int d) {
  const char* xyz[3] = {"x", "y", "z"};
  std::string s = num(w.phase);
  for (int j = 0; j < d; ++j) s += "+" + num(w.k[j]) + "*" + xyz[j];
  return s;
}

double dot(const double* a, const double* b, int d) {
  double s = 0;
  for (int i = 0; i < d; ++i) s += a[i] * b[i];
  return s;
}

double arg(const Wave& w, const grid::Point& p, int d) { return w.phase + dot(w.k, p.data(), d); }

solver::Vector solve(const LinearSystem& s) {
  Eigen::SparseMatrix<double> A = s.A;
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt(A);
  EXPECT_EQ(llt.info(), Eigen::Success);
  return llt.solve(s.b);
}

double rate(double coarse, double fine) { return std::log2(coarse / fine); }

void check_rates(const char* what, CellType t, const std::vector<int>& ns, const std::vector<double>& l2,
                 const std::vector<double>& en) {
  for (size_t l = 0; l < ns.size(); ++l) {
    std::printf("%s %s n=%3d  L2 %.4e", what, grid::name(t), ns[l], l2[l]);
    if (l > 0) std::printf(" (rate %.3f)", rate(l2[l - 1], l2[l]));
    std::printf("  energy %.4e", en[l]);
    if (l > 0) std::printf(" (rate %.3f)", rate(en[l - 1], en[l]));
    std::printf("\n");
  }
  for (size_t l = 1; l < ns.size(); ++l) {
    EXPECT_NEAR(rate(l2[l - 1], l2[l]), 2.0, 0.15) << what << " " << grid::name(t) << " n=" << ns[l];
    EXPECT_NEAR(rate(en[l - 1], en[l]), 1.0, 0.15) << what << " " << grid::name(t) << " n=" << ns[l];
  }
}

std::vector<int> levels(CellType t) {
  return grid::cell_dimension(t) == 2 ? std::vector<int>{8, 16, 32, 64} : std::vector<int>{3, 6, 12, 24};
}

class ContactManufactured : public ::testing::TestWithParam<CellType> {};

TEST_P(ContactManufactured, Laplace) {
  const CellType t = GetParam();
  const int d = grid::cell_dimension(t);
  const double kappa = 2.0;
  // u = Σ c sin(k·x+φ), −κΔu = κ Σ c |k|² sin(k·x+φ), flux on x = 1: κ Σ c k_x cos(...).
  std::string u_text, f_text, g_text;
  for (const Wave& w : waves) {
    const std::string s = "sin(" + argument(w, d) + ")", c = "cos(" + argument(w, d) + ")";
    u_text += "+" + num(w.a[0]) + "*" + s;
    f_text += "+" + num(kappa * w.a[0] * dot(w.k, w.k, d)) + "*" + s;
    g_text += "+" + num(kappa * w.a[0] * w.k[0]) + "*" + c;
  }
  std::vector<BoundaryCondition> bcs;
  for (const auto& b : test::all_boundaries(d))
    if (b != "right") bcs.push_back({b, Kind::dirichlet, {Expression(u_text), {}, {}}});
  bcs.push_back({"right", Kind::neumann, {Expression(g_text), {}, {}}});
  auto exact = [d](const grid::Point& p) {
    double u = 0;
    for (const Wave& w : waves) u += w.a[0] * std::sin(arg(w, p, d));
    return std::array<double, 3>{u, 0, 0};
  };
  auto gradient = [d](const grid::Point& p) {
    std::array<double, 9> g{};
    for (const Wave& w : waves)
      for (int j = 0; j < d; ++j) g[j] += w.a[0] * w.k[j] * std::cos(arg(w, p, d));
    return g;
  };
  std::vector<int> ns = levels(t);
  std::vector<double> l2, h1;
  for (int n : ns) {
    const grid::Mesh m = test::structured_mesh(t, n, 0.0);
    const LinearSystem s = assemble_laplace(m, {{1, kappa}}, Expression(f_text), bcs);
    check_rigid_modes_fixed(m, s.fixed, 1);
    const solver::Vector u = solve(s);
    l2.push_back(l2_error(m, u, 1, exact));
    h1.push_back(h1_seminorm_error(m, u, 1, gradient));
  }
  check_rates("laplace", t, ns, l2, h1);
}

TEST_P(ContactManufactured, Elasticity) {
  const CellType t = GetParam();
  const int d = grid::cell_dimension(t);
  const LinearElasticMaterial mat{1.0, 0.3};
  const double lambda = mat.lambda(), mu = mat.mu();
  // u = Σ a sin(k·x+φ): f = −div σ = Σ [(λ+μ)(a·k) k + μ|k|² a] sin(...),
  // traction on x = 1 (n = e_x): σn = Σ [λ(a·k) e_x + μ(a k_x + k a_x)] cos(...).
  std::vector<std::string> u_text(d), f_text(d), t_text(d);
  for (const Wave& w : waves) {
    const std::string s = "sin(" + argument(w, d) + ")", c = "cos(" + argument(w, d) + ")";
    const double ak = dot(w.a, w.k, d), kk = dot(w.k, w.k, d);
    for (int i = 0; i < d; ++i) {
      u_text[i] += "+" + num(w.a[i]) + "*" + s;
      f_text[i] += "+" + num((lambda + mu) * ak * w.k[i] + mu * kk * w.a[i]) + "*" + s;
      t_text[i] += "+" + num(lambda * ak * (i == 0) + mu * (w.a[i] * w.k[0] + w.k[i] * w.a[0])) + "*" + c;
    }
  }
  std::vector<BoundaryCondition> bcs;
  for (const auto& b : test::all_boundaries(d)) {
    BoundaryCondition bc{b, b == "right" ? Kind::neumann : Kind::dirichlet, {}};
    for (int i = 0; i < d; ++i) bc.value[i] = Expression(b == "right" ? t_text[i] : u_text[i]);
    bcs.push_back(bc);
  }
  const VectorExpression f(f_text);
  auto exact = [d](const grid::Point& p) {
    std::array<double, 3> u{};
    for (const Wave& w : waves)
      for (int i = 0; i < d; ++i) u[i] += w.a[i] * std::sin(arg(w, p, d));
    return u;
  };
  auto gradient = [d](const grid::Point& p) {
    std::array<double, 9> g{};
    for (const Wave& w : waves) {
      const double c = std::cos(arg(w, p, d));
      for (int i = 0; i < d; ++i)
        for (int j = 0; j < d; ++j) g[3 * i + j] += w.a[i] * w.k[j] * c;
    }
    return g;
  };
  const std::map<int, LinearElasticMaterial> materials{{1, mat}};
  std::vector<int> ns = levels(t);
  std::vector<double> l2, en;
  for (int n : ns) {
    const grid::Mesh m = test::structured_mesh(t, n, 0.0);
    const LinearSystem s = assemble_elasticity(m, materials, f, bcs);
    check_rigid_modes_fixed(m, s.fixed, d);
    const solver::Vector u = solve(s);
    l2.push_back(l2_error(m, u, d, exact));
    en.push_back(energy_error(m, materials, u, gradient));
  }
  check_rates("elasticity", t, ns, l2, en);
}

INSTANTIATE_TEST_SUITE_P(Cells, ContactManufactured,
                         ::testing::Values(CellType::tri3, CellType::quad4, CellType::tet4, CellType::hex8),
                         [](const auto& info) { return std::string(grid::name(info.param)); });

}  // namespace
}  // namespace cmg::contact
