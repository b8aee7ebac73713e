// The mortar basis change x = T x̃ (transfer/basis_change.hh) on two
// stacked non-matching bodies (2D quad4, 3D hex8 and tet4): T T⁻¹ = I,
// linear displacement fields have ũ_p = 0 at every constrained slave node
// (the patch test in the new variables), Tᵀ A T and T⁻¹ P agree with dense
// products and keep the block pattern, the normal bounds are the gap; and
// the standard (Lagrange) basis on tied interfaces, where W = D_SS⁻¹[M, −D_SB]:
// x = T x̃ with x̃_S = 0 satisfies D u_s − M u_m = 0 exactly.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "test_transfer_meshes.hh"
#include "transfer/basis_change.hh"

using namespace cmg;
using namespace cmg::transfer;
using grid::CellType;

namespace {

struct TwoBodies {
  grid::Mesh slave, master;
};

TwoBodies two_bodies(CellType t, double gap) {
  const auto rigid = test::rigid_map(0.3, grid::cell_dimension(t) == 3 ? 0.2 : 0.0, {0.1, 0.2, 0.0});
  TwoBodies b;
  if (grid::cell_dimension(t) == 2) {
    b.slave = test::block_mesh(t, {6, 3, 0}, {0, -0.5, 0}, {1, 0, 0}, rigid);
    b.master = test::block_mesh(t, {19, 4, 0}, {-0.1, gap, 0}, {1.1, gap + 0.5, 0}, rigid);
  } else {
    b.slave = test::block_mesh(t, {3, 4, 2}, {0, 0, -0.5}, {1, 1, 0}, rigid);
    b.master = test::block_mesh(t, {10, 13, 1}, {-0.1, -0.05, gap}, {1.1, 1.07, gap + 0.4}, rigid);
  }
  return b;
}

std::vector<std::string> top(const grid::Mesh& m) { return {m.dim == 2 ? "ymax" : "zmax"}; }
std::vector<std::string> bottom(const grid::Mesh& m) { return {m.dim == 2 ? "ymin" : "zmin"}; }

// An SPD matrix with full d×d blocks on the node graph of both meshes:
// (graph Laplacian ⊗ S) + I.
Matrix block_spd(const TwoBodies& b, int d) {
  std::vector<Eigen::Triplet<double>> t;
  const Eigen::Matrix3d S = (Eigen::Matrix3d() << 2, 0.5, 0.2, 0.5, 1.5, 0.3, 0.2, 0.3, 1).finished();
  int offset = 0;
  for (const grid::Mesh* m : {&b.slave, &b.master}) {
    const int npc = grid::nodes_per_cell(m->cell_type);
    for (int c = 0; c < m->n_cells(); ++c)
      for (int i = 0; i < npc; ++i)
        for (int j = 0; j < npc; ++j) {
          if (i == j) continue;
          const int p = offset + m->cell_node(c, i), q = offset + m->cell_node(c, j);
          for (int r = 0; r < d; ++r)
            for (int s = 0; s < d; ++s) {
              t.emplace_back(d * p + r, d * q + s, -S(r, s));
              t.emplace_back(d * p + r, d * p + s, S(r, s));
            }
        }
    offset += m->n_nodes();
  }
  const int n = d * offset;
  for (int k = 0; k < n; ++k) t.emplace_back(k, k, 1.0);
  Matrix A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

Eigen::VectorXd linear_displacement(const TwoBodies& b, int d) {
  Eigen::VectorXd u(d * (b.slave.n_nodes() + b.master.n_nodes()));
  int k = 0;
  for (const grid::Mesh* m : {&b.slave, &b.master})
    for (const auto& x : m->nodes) {
      const double v[3] = {0.1 + 0.3 * x[0] - 0.2 * x[1] + 0.5 * x[2], -0.2 + 0.7 * x[0] + 0.1 * x[1] - 0.4 * x[2],
                           0.3 - 0.1 * x[0] + 0.6 * x[1] + 0.2 * x[2]};
      for (int j = 0; j < d; ++j) u[k++] = v[j];
    }
  return u;
}

bool full_blocks(const Matrix& A, int d) {
  std::map<std::pair<int, int>, int> count;  // stored entries per d×d block
  for (int r = 0; r < A.rows(); ++r)
    for (Matrix::InnerIterator it(A, r); it; ++it) ++count[{r / d, static_cast<int>(it.col()) / d}];
  for (const auto& [block, k] : count)
    if (k != d * d) return false;
  return true;
}

}  // namespace

TEST(TransferBasisChange, TwoBodies) {
  // gap = 0: linear fields reproduced; gap > 0: the bounds.
  for (CellType t : {CellType::quad4, CellType::hex8, CellType::tet4})
    for (SurfaceBoundary boundary : {SurfaceBoundary::keep, SurfaceBoundary::remove})
      for (double gap : {0.0, 0.02}) {
        if (t == CellType::tet4 && boundary == SurfaceBoundary::remove) continue;  // corner faces all rim
        const std::string what = std::string(grid::name(t)) +
                                 (boundary == SurfaceBoundary::keep ? " keep" : " remove") + " gap " +
                                 std::to_string(gap);
        const int d = grid::cell_dimension(t);
        const TwoBodies b = two_bodies(t, gap);
        MortarOptions o;
        o.boundary = boundary;
        o.search_distance = 0.05;
        const MortarCoupling c(b.slave, top(b.slave), b.master, bottom(b.master), o);
        const MortarBasisChange bc(c, stacked_layout(c, b.slave.n_nodes(), b.master.n_nodes(), d));
        const int n = bc.n_dofs();
        ASSERT_EQ(n, d * (b.slave.n_nodes() + b.master.n_nodes())) << what;

        // Products are checked on random vectors (dense n³ would be slow).
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> r(-1, 1);
        auto random = [&](int size) {
          Eigen::VectorXd v(size);
          for (int i = 0; i < size; ++i) v[i] = r(rng);
          return v;
        };
        const Matrix& T = bc.T();
        const Matrix& Ti = bc.T_inverse();
        const Eigen::VectorXd v = random(n);
        EXPECT_LT((T * (Ti * v) - v).cwiseAbs().maxCoeff(), 1e-14) << what;
        EXPECT_LT((Ti * (T * v) - v).cwiseAbs().maxCoeff(), 1e-14) << what;

        // Linear fields: ũ_p = 0 at the constrained slave nodes, ũ = u elsewhere.
        const Eigen::VectorXd u = linear_displacement(b, d);
        const Eigen::VectorXd ut = bc.to_transformed(u);
        std::vector<char> constrained(n / d, 0);
        for (int p : bc.constrained_nodes()) constrained[p] = 1;
        double err = 0, other = 0;
        for (int p = 0; p < n / d; ++p)
          for (int j = 0; j < d; ++j) {
            if (constrained[p])
              err = std::max(err, std::fabs(ut[d * p + j]));
            else
              other = std::max(other, std::fabs(ut[d * p + j] - u[d * p + j]));
          }
        if (gap == 0) {
          EXPECT_LT(err, 1e-12) << what;
        }
        EXPECT_EQ(other, 0.0) << what;
        EXPECT_LT((bc.to_original(ut) - u).cwiseAbs().maxCoeff(), 1e-14) << what;
        const int n_rim = boundary == SurfaceBoundary::remove ? (d == 2 ? 2 : 2 * (3 + 4)) : 0;
        EXPECT_EQ(static_cast<int>(bc.constrained_nodes().size()), c.n_slave_nodes() - n_rim) << what;

        // Normal bounds of parallel flat surfaces: the gap (with removed rim
        // nodes, whose D_pb enter ũ_p: gap · Σ_q D_pq / D_pp).
        const Eigen::VectorXd dsum = c.D() * Eigen::VectorXd::Ones(c.n_slave_nodes());
        for (int p = 0, k = 0; p < c.n_slave_nodes(); ++p)
          if (c.has_multiplier()[p]) {
            EXPECT_NEAR(bc.normal_bound()[k++], gap * dsum[p] / c.d_diagonal()[p], 1e-13) << what;
          }

        // Tᵀ A T, T⁻¹ P, Tᵀ b against dense products.
        const Matrix A = block_spd(b, d);
        const Matrix At = bc.transform_matrix(A);
        const Eigen::VectorXd Av = At * v;
        const double scale = Av.cwiseAbs().maxCoeff();
        EXPECT_LT((Av - T.transpose() * (A * (T * v))).cwiseAbs().maxCoeff(), 1e-14 * scale) << what;
        const Matrix Att = At.transpose();
        EXPECT_LT((Av - Att * v).cwiseAbs().maxCoeff(), 1e-14 * scale) << what;  // symmetric
        EXPECT_TRUE(full_blocks(At, d)) << what;
        std::vector<Eigen::Triplet<double>> pt;
        for (int i = 0; i < n; ++i) pt.emplace_back(i, i % 17, r(rng)), pt.emplace_back(i, (5 * i) % 17, r(rng));
        Matrix P(n, 17);
        P.setFromTriplets(pt.begin(), pt.end());
        const Eigen::VectorXd w = random(17);
        EXPECT_LT((bc.transform_prolongation(P) * w - Ti * (P * w)).cwiseAbs().maxCoeff(), 1e-14) << what;
        EXPECT_LT((bc.transform_rhs(v) - T.transpose() * v).cwiseAbs().maxCoeff(), 1e-14) << what;
      }
}

TEST(TransferBasisChange, StandardBasisTied) {
  // hex8 "distorted": non-parallelogram slave faces, on which the crosspoint
  // modification makes D_SS unsymmetric (the LU path).
  struct Case {
    CellType t;
    SurfaceBoundary boundary;
    bool distorted;
  };
  const Case cases[] = {
      {CellType::quad4, SurfaceBoundary::keep, false}, {CellType::quad4, SurfaceBoundary::remove, false},
      {CellType::hex8, SurfaceBoundary::keep, false},  {CellType::hex8, SurfaceBoundary::remove, false},
      {CellType::hex8, SurfaceBoundary::remove, true}, {CellType::tet4, SurfaceBoundary::keep, false}};
  for (const Case& k : cases) {
    const std::string what = std::string(grid::name(k.t)) +
                             (k.boundary == SurfaceBoundary::keep ? " keep" : " remove") +
                             (k.distorted ? " distorted" : "");
    const int d = grid::cell_dimension(k.t);
    TwoBodies b = two_bodies(k.t, 0.0);
    if (k.distorted)
      b.slave =
          test::block_mesh(k.t, {3, 4, 2}, {0, 0, -0.5}, {1, 1, 0},
                           test::rigid_map(0.3, 0.2, {0.1, 0.2, 0.0}, test::distortion(0.08, {0, 0, -0.5}, {1, 1, 0})));
    MortarOptions o;
    o.basis = MultiplierBasis::standard;
    o.boundary = k.boundary;
    o.search_distance = 0.05;
    const MortarCoupling c(b.slave, top(b.slave), b.master, bottom(b.master), o);
    const MortarBasisChange bc(c, stacked_layout(c, b.slave.n_nodes(), b.master.n_nodes(), d), Interface::tied);
    const int n = bc.n_dofs();
    const int ns = b.slave.n_nodes();
    std::printf("standard basis %s: %d constrained nodes, %ld entries of W\n", what.c_str(),
                static_cast<int>(bc.constrained_nodes().size()), bc.coupling_entries());

    std::mt19937 rng(5);
    std::uniform_real_distribution<double> r(-1, 1);
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = r(rng);
    EXPECT_LT((bc.T() * (bc.T_inverse() * v) - v).cwiseAbs().maxCoeff(), 1e-13) << what;

    // Random x̃ with x̃_S = 0: x = T x̃ satisfies the tied constraint
    // Σ_q D_pq u_q − Σ_k M_pk u_k = 0 at every multiplier row p.
    Eigen::VectorXd xt = v;
    for (int p : bc.constrained_nodes())
      for (int j = 0; j < d; ++j) xt[d * p + j] = 0.0;
    const Eigen::VectorXd x = bc.to_original(xt);
    double worst = 0, scale = 0;
    for (int j = 0; j < d; ++j) {
      Eigen::VectorXd us(c.n_slave_nodes()), um(c.n_master_nodes());
      for (int q = 0; q < c.n_slave_nodes(); ++q) us[q] = x[d * c.slave().mesh_node[q] + j];
      for (int m = 0; m < c.n_master_nodes(); ++m) um[m] = x[d * (ns + c.master().mesh_node[m]) + j];
      const Eigen::VectorXd res = c.D() * us - c.M() * um;
      const Eigen::VectorXd mu = c.M() * um;
      for (int p = 0; p < c.n_slave_nodes(); ++p)
        if (c.has_multiplier()[p])
          worst = std::max(worst, std::fabs(res[p])), scale = std::max(scale, std::fabs(mu[p]));
    }
    EXPECT_GT(scale, 0.0) << what;
    EXPECT_LT(worst, 1e-13 * scale) << what;

    // Patch test in the new variables: linear fields have ũ_S = 0.
    const Eigen::VectorXd u = linear_displacement(b, d);
    const Eigen::VectorXd ut = bc.to_transformed(u);
    double err = 0;
    for (int p : bc.constrained_nodes())
      for (int j = 0; j < d; ++j) err = std::max(err, std::fabs(ut[d * p + j]));
    EXPECT_LT(err, 1e-12) << what;

    // Tᵀ A T against the product, symmetric, full blocks.
    const Matrix A = block_spd(b, d);
    const Matrix At = bc.transform_matrix(A);
    const Eigen::VectorXd Av = At * v;
    const double s = Av.cwiseAbs().maxCoeff();
    EXPECT_LT((Av - bc.T().transpose() * (A * (bc.T() * v))).cwiseAbs().maxCoeff(), 1e-13 * s) << what;
    const Matrix Att = At.transpose();
    EXPECT_LT((Av - Att * v).cwiseAbs().maxCoeff(), 1e-13 * s) << what;
    EXPECT_TRUE(full_blocks(At, d)) << what;
  }
}

TEST(TransferBasisChange, StandardBasisBoundIsTheGap) {
  // Parallel flat surfaces at distance g, slave fully covered, no rim
  // removal: G = g n D_SS 1, so n_p·(D_SS⁻¹ G)_p = g.
  for (CellType t : {CellType::quad4, CellType::hex8}) {
    const TwoBodies b = two_bodies(t, 0.02);
    MortarOptions o;
    o.basis = MultiplierBasis::standard;
    o.search_distance = 0.05;
    const MortarCoupling c(b.slave, top(b.slave), b.master, bottom(b.master), o);
    const int d = grid::cell_dimension(t);
    const MortarBasisChange bc(c, stacked_layout(c, b.slave.n_nodes(), b.master.n_nodes(), d), Interface::tied);
    ASSERT_EQ(static_cast<int>(bc.normal_bound().size()), c.n_slave_nodes());
    for (double g : bc.normal_bound()) EXPECT_NEAR(g, 0.02, 1e-13) << grid::name(t);
  }
}

TEST(TransferBasisChange, RejectsWhatItCannotDo) {
  const TwoBodies b = two_bodies(CellType::quad4, 0.0);
  MortarOptions o;
  o.basis = MultiplierBasis::standard;
  const MortarCoupling standard(b.slave, top(b.slave), b.master, bottom(b.master), o);
  const DofLayout layout = stacked_layout(standard, b.slave.n_nodes(), b.master.n_nodes(), 2);
  // The standard basis for contact: no box per node.
  EXPECT_THROW(MortarBasisChange(standard, layout), std::invalid_argument);
  EXPECT_THROW(MortarBasisChange(standard, layout, Interface::contact), std::invalid_argument);
  EXPECT_NO_THROW(MortarBasisChange(standard, layout, Interface::tied));

  const MortarCoupling dual(b.slave, top(b.slave), b.master, bottom(b.master));
  DofLayout bad = stacked_layout(dual, b.slave.n_nodes(), b.master.n_nodes(), 2);
  bad.master_node.pop_back();
  EXPECT_THROW(MortarBasisChange(dual, bad), std::invalid_argument);
  // Master nodes numbered onto slave nodes (e.g. a wrong layout): refused.
  DofLayout shared = same_mesh_layout(dual, std::max(b.slave.n_nodes(), b.master.n_nodes()), 2);
  shared.master_node.assign(dual.n_master_nodes(), dual.slave().mesh_node[1]);
  EXPECT_THROW(MortarBasisChange(dual, shared), std::invalid_argument);
}
