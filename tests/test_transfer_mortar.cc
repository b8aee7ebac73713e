// Verification of the mortar coupling (transfer/mortar_coupling.hh):
//  * flat non-matching interfaces in 2D (line2) and 3D (tri3, quad4, also
//    distorted non-affine quads, mixed tri/quad), mesh size ratio ≥ 3, in
//    both directions, rotated out of the coordinate planes: Σ_k M_pk = D_pp
//    on covered slave nodes, Σ D = overlapped area, the patch test
//    M·u_master = D·u_slave for linear u, weighted gaps — all to 1e-12;
//  * the same where slave and master grid lines coincide (refined glued
//    blocks of data/), every face covered at most once;
//  * curved interfaces (concentric cylinder arcs / sectors, warped quads):
//    Σ D converges to the exact overlap area, weighted gaps to the gap;
//  * the timing of the coupling build at three surface sizes.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <tuple>

#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"
#include "test_transfer_meshes.hh"
#include "transfer/detail/contact_search.hh"
#include "transfer/detail/face_geometry.hh"
#include "transfer/mortar_coupling.hh"

using namespace cmg;
using namespace cmg::transfer;
using grid::CellType;

namespace {

double sum_all(const Matrix& A) {
  double s = 0;
  for (int k = 0; k < A.outerSize(); ++k)
    for (Matrix::InnerIterator it(A, k); it; ++it) s += it.value();
  return s;
}

Eigen::VectorXd row_sums(const Matrix& A) { return A * Eigen::VectorXd::Ones(A.cols()); }

// A linear vector field.
Vec3 linear_field(const grid::Point& x) {
  return Vec3(0.3 + 1.1 * x[0] - 0.7 * x[1] + 0.2 * x[2], -0.4 + 0.5 * x[0] + 0.9 * x[1] - 1.3 * x[2],
              0.8 - 0.6 * x[0] + 0.3 * x[1] + 0.4 * x[2]);
}

Eigen::MatrixXd nodal(const Surface& s, Vec3 (*f)(const grid::Point&)) {
  Eigen::MatrixXd u(s.n_nodes(), 3);
  for (int p = 0; p < s.n_nodes(); ++p) u.row(p) = f(s.x[p]).transpose();
  return u;
}

Vec3 coordinates(const grid::Point& x) { return Vec3(x[0], x[1], x[2]); }

struct Checks {
  double row_sum = 0;       ///< max |Σ_k M_pk − Σ_q D_pq| over multiplier nodes
  double diag_sum = 0;      ///< max |Σ_k M_pk − D_pp| over fully covered nodes (dual)
  double patch = 0;         ///< max |(M u_m − D u_s)_p| for the linear field
  double gap_identity = 0;  ///< max |g̃_p − n_p·(M x_m − D x_s)_p|
  int covered = 0;          ///< fully covered slave nodes
};

Checks check(const MortarCoupling& c) {
  Checks r;
  const Eigen::VectorXd m = row_sums(c.M()), d = row_sums(c.D());
  const Eigen::MatrixXd du = c.D() * nodal(c.slave(), linear_field);
  const Eigen::MatrixXd mu = c.M() * nodal(c.master(), linear_field);
  const Eigen::MatrixXd dx = c.D() * nodal(c.slave(), coordinates);
  const Eigen::MatrixXd mx = c.M() * nodal(c.master(), coordinates);
  for (int p = 0; p < c.n_slave_nodes(); ++p) {
    if (!c.has_multiplier()[p]) continue;
    r.row_sum = std::max(r.row_sum, std::fabs(m[p] - d[p]));
    r.patch = std::max(r.patch, (mu.row(p) - du.row(p)).cwiseAbs().maxCoeff());
    const auto& n = c.normals()[p];
    const Eigen::RowVector3d g = mx.row(p) - dx.row(p);
    r.gap_identity =
        std::max(r.gap_identity, std::fabs(c.weighted_gap()[p] - (n[0] * g[0] + n[1] * g[1] + n[2] * g[2])));
    if (c.coverage()[p] >= 1 - 1e-12) {
      ++r.covered;
      if (c.options().basis == MultiplierBasis::dual)
        r.diag_sum = std::max(r.diag_sum, std::fabs(m[p] - c.d_diagonal()[p]));
    }
  }
  return r;
}

bool is_diagonal(const Matrix& A) {
  for (int k = 0; k < A.outerSize(); ++k)
    for (Matrix::InnerIterator it(A, k); it; ++it)
      if (it.row() != it.col() && it.value() != 0.0) return false;
  return true;
}

// Slave: top of [0,1] x [-0.4,0] (2D) or [0,1]² x [-0.3,0] (3D), n_s cells
// along the interface; master: bottom of [x0,x1] (x [y0,y1]) x [gap, ...]
// with n_m cells. Both rigidly rotated. Returns the exact overlap measure.
struct Flat {
  grid::Mesh slave, master;
  double overlap;
  std::vector<std::string> slave_side, master_side;
};

Flat flat_interface(CellType ts, CellType tm, int ns, int nm, grid::Point lo, grid::Point hi, double gap,
                    bool distort = false) {
  Flat f;
  const int d = grid::cell_dimension(ts);
  const auto rigid = test::rigid_map(0.47, d == 3 ? 0.31 : 0.0, {0.2, -0.1, 0.05});
  if (d == 2) {
    f.slave = test::block_mesh(ts, {ns, 2, 0}, {0, -0.4, 0}, {1, 0, 0}, rigid);
    f.master = test::block_mesh(tm, {nm, 3, 0}, {lo[0], gap, 0}, {hi[0], gap + 0.5, 0}, rigid);
    f.slave_side = {"ymax"}, f.master_side = {"ymin"};
    f.overlap = std::max(0.0, std::min(1.0, hi[0]) - std::max(0.0, lo[0]));
  } else {
    const auto ds =
        distort ? test::rigid_map(0.47, 0.31, {0.2, -0.1, 0.05}, test::distortion(0.08, {0, 0, 0}, {1, 1, 0})) : rigid;
    const auto dm = distort ? test::rigid_map(0.47, 0.31, {0.2, -0.1, 0.05}, test::distortion(-0.06, lo, hi)) : rigid;
    f.slave = test::block_mesh(ts, {ns, ns + 1, 1}, {0, 0, -0.3}, {1, 1, 0}, ds);
    f.master = test::block_mesh(tm, {nm, nm - 1, 1}, {lo[0], lo[1], gap}, {hi[0], hi[1], gap + 0.4}, dm);
    f.slave_side = {"zmax"}, f.master_side = {"zmin"};
    f.overlap = std::max(0.0, std::min(1.0, hi[0]) - std::max(0.0, lo[0])) *
                std::max(0.0, std::min(1.0, hi[1]) - std::max(0.0, lo[1]));
  }
  return f;
}

struct FlatCase {
  CellType slave, master;
  int ns, nm;
  bool distort;
};

std::string label(const FlatCase& c) {
  return std::string(grid::name(c.slave)) + "/" + grid::name(c.master) + " " + std::to_string(c.ns) + ":" +
         std::to_string(c.nm) + (c.distort ? " distorted" : "");
}

const FlatCase flat_cases[] = {
    {CellType::quad4, CellType::quad4, 7, 23, false}, {CellType::tri3, CellType::quad4, 22, 7, false},
    {CellType::tet4, CellType::tet4, 4, 13, false},   {CellType::tet4, CellType::tet4, 13, 4, false},
    {CellType::hex8, CellType::hex8, 4, 13, false},   {CellType::hex8, CellType::hex8, 13, 4, false},
    {CellType::hex8, CellType::hex8, 4, 13, true},    {CellType::hex8, CellType::tet4, 13, 4, true},
    {CellType::tet4, CellType::hex8, 4, 14, true},
};

}  // namespace

TEST(TransferMortar, FlatInterfaceFullyCovered) {
  // gap = 0: the patch test; gap > 0: parallel surfaces, g̃_p = gap · Σ_q D_pq.
  for (const FlatCase& fc : flat_cases)
    for (double gap : {0.0, 0.013}) {
      const Flat f =
          flat_interface(fc.slave, fc.master, fc.ns, fc.nm, {-0.07, -0.11, 0}, {1.09, 1.05, 0}, gap, fc.distort);
      for (MultiplierBasis basis : {MultiplierBasis::dual, MultiplierBasis::standard}) {
        MortarOptions o;
        o.basis = basis;
        o.search_distance = 0.05;
        const MortarCoupling c(f.slave, f.slave_side, f.master, f.master_side, o);
        const std::string what =
            label(fc) + (basis == MultiplierBasis::dual ? " dual" : " standard") + " gap " + std::to_string(gap);
        const Checks r = check(c);
        EXPECT_EQ(r.covered, c.n_slave_nodes()) << what;
        EXPECT_LT(r.diag_sum, 1e-12) << what;
        EXPECT_LT(r.row_sum, 1e-12) << what;
        EXPECT_NEAR(sum_all(c.D()), f.overlap, 1e-12) << what;
        EXPECT_NEAR(c.overlap_area(), f.overlap, 1e-12) << what;
        if (gap == 0) {
          EXPECT_LT(r.patch, 1e-12) << what;
        }
        EXPECT_LT(r.gap_identity, 1e-12) << what;
        if (basis == MultiplierBasis::dual) {
          EXPECT_TRUE(is_diagonal(c.D())) << what;
        }
        const Eigen::VectorXd d = row_sums(c.D());
        double gap_error = 0;
        for (int p = 0; p < c.n_slave_nodes(); ++p)
          gap_error = std::max(gap_error, std::fabs(c.weighted_gap()[p] - gap * d[p]));
        EXPECT_LT(gap_error, 1e-13) << what;
        EXPECT_EQ(c.statistics().projection_failures, 0) << what;
        EXPECT_EQ(c.statistics().lost_points, 0) << what;
        EXPECT_EQ(c.statistics().dropped_faces, 0) << what;
        EXPECT_EQ(c.statistics().sliver_faces, 0) << what;
      }
    }
}

TEST(TransferMortar, FlatInterfacePartiallyCovered) {
  // The master covers [0.37, 1.41] x [-0.23, 0.71] of the slave's [0,1]²:
  // the slave rim is partially covered, so the dual basis is built on the
  // covered part of those faces (Popp et al. 2013) and D stays diagonal.
  for (const FlatCase& fc : flat_cases) {
    const Flat f =
        flat_interface(fc.slave, fc.master, fc.ns, fc.nm, {0.37, -0.23, 0}, {1.41, 0.71, 0}, 0.0, fc.distort);
    for (MultiplierBasis basis : {MultiplierBasis::dual, MultiplierBasis::standard}) {
      MortarOptions o;
      o.basis = basis;
      const MortarCoupling c(f.slave, f.slave_side, f.master, f.master_side, o);
      const std::string what = label(fc) + (basis == MultiplierBasis::dual ? " dual" : " standard");
      const Checks r = check(c);
      EXPECT_GT(r.covered, 0) << what;
      EXPECT_LT(r.covered, c.n_slave_nodes()) << what;
      EXPECT_LT(r.diag_sum, 1e-12) << what;
      EXPECT_LT(r.row_sum, 1e-12) << what;  // dual: Σ_k M_pk = D_pp on partly covered nodes too
      EXPECT_NEAR(sum_all(c.D()), f.overlap, 1e-12) << what;
      EXPECT_LT(r.patch, 1e-12) << what;
      EXPECT_LT(r.gap_identity, 1e-12) << what;
      if (basis == MultiplierBasis::dual) {
        EXPECT_TRUE(is_diagonal(c.D())) << what;
        for (int p = 0; p < c.n_slave_nodes(); ++p)
          if (c.coverage()[p] > 0) {
            EXPECT_GT(c.d_diagonal()[p], 0) << what << " node " << p;
          }
      }
    }
  }
}

TEST(TransferMortar, SurfaceBoundaryRemoved) {
  // Wohlmuth's crosspoint modification: no multipliers on the slave rim,
  // D gets rim columns; the mortar identities hold on the interior rows.
  // tri3 slaves have corner triangles with only rim nodes: they are given
  // to the nearest interior multipliers, so Σ D is still the overlap.
  for (const FlatCase& fc : flat_cases) {
    const Flat f =
        flat_interface(fc.slave, fc.master, fc.ns, fc.nm, {-0.07, -0.11, 0}, {1.09, 1.05, 0}, 0.0, fc.distort);
    for (MultiplierBasis basis : {MultiplierBasis::dual, MultiplierBasis::standard}) {
      MortarOptions o;
      o.basis = basis;
      o.boundary = SurfaceBoundary::remove;
      const MortarCoupling c(f.slave, f.slave_side, f.master, f.master_side, o);
      const std::string what = label(fc) + (basis == MultiplierBasis::dual ? " dual" : " standard");
      const Checks r = check(c);
      EXPECT_LT(r.row_sum, 1e-12) << what;
      EXPECT_LT(r.patch, 1e-12) << what;
      EXPECT_NEAR(sum_all(c.D()), f.overlap, 1e-12) << what;  // constants stay in the multiplier space
      EXPECT_EQ(c.statistics().dropped_faces, 0) << what;
      if (fc.slave == CellType::tet4) {
        EXPECT_GT(c.statistics().rim_faces, 0) << what;
      }
      for (int p = 0; p < c.n_slave_nodes(); ++p) {
        EXPECT_EQ(c.has_multiplier()[p], !c.on_surface_boundary()[p]) << what;
        if (c.on_surface_boundary()[p]) {
          EXPECT_EQ(c.M().row(p).nonZeros(), 0) << what;
        }
      }
    }
  }
}

namespace {

// Per slave face f: the covered measure ω_f against the whole master (a
// coupling of f alone; flat faces, so its normals are the surface's) and
// |f|. Returns max ω_f / |f| − 1 and min ω_f / |f| − 1.
std::array<double, 2> face_coverage_excess(const MortarCoupling& c) {
  const Surface& s = c.slave();
  std::array<double, 2> r = {-1e300, 1e300};
  for (int f = 0; f < s.n_faces(); ++f) {
    Surface one = s;
    one.faces.assign(s.faces.begin() + f * s.nodes_per_face(), s.faces.begin() + (f + 1) * s.nodes_per_face());
    one.mesh_facet = {s.mesh_facet[f]};
    double nodal[4], area = 0;
    face_node_areas(s, f, nodal);
    for (int a = 0; a < s.nodes_per_face(); ++a) area += nodal[a];
    const double ratio = MortarCoupling(one, c.master(), c.options()).overlap_area() / area - 1;
    r[0] = std::max(r[0], ratio), r[1] = std::min(r[1], ratio);
  }
  return r;
}

void expect_exact_flat_overlap(const MortarCoupling& c, double overlap, const std::string& what) {
  EXPECT_NEAR(sum_all(c.D()), overlap, 1e-12) << what;
  EXPECT_NEAR(c.overlap_area(), overlap, 1e-12) << what;
  const auto excess = face_coverage_excess(c);
  std::printf("%s: overlap area - exact %.2e, per face omega/|f| - 1 in [%.2e, %.2e]\n", what.c_str(),
              c.overlap_area() - overlap, excess[1], excess[0]);
  EXPECT_LE(excess[0], 1e-12) << what;  // no face covered more than once
}

}  // namespace

// Non-matching meshes whose grid lines partly coincide — the flat cases
// above shift the master so that they never do: the glued blocks of
// data/glued_blocks_3d.geo (3 and 7, 2 and 3 divisions, refined: lines
// shared every 1/4 or 1/2, and the whole rim), and the same division counts
// as rotated blocks. Slave and master edges are then collinear up to
// round-off, where CGAL's triangle intersection with inexact constructions
// put vertices far outside both triangles: faces counted up to 1.9 times
// (3/7 level 2, hex: overlap area 1.00138; 2/3 level 2: 0.99916; tet 3/7
// level 1: 0.99773), and the hex glued patch test failed from level 2 on.
TEST(TransferMortar, FlatInterfaceWithCoincidingGridLines) {
  MortarOptions o;  // surface boundary kept: every face counts
  for (int recombine : {1, 0})
    for (const auto& [n, m, level] : {std::array<int, 3>{3, 7, 2}, std::array<int, 3>{2, 3, 3}}) {
      grid::MeshReadOptions ro;
      ro.parameters = {{"N", n}, {"M", m}, {"recombine", recombine}};
      grid::LoadedMesh loaded = grid::load_mesh(std::string(CONTACTMG_DATA_DIR) + "/glued_blocks_3d.geo", ro);
      const grid::GridHierarchy h(std::move(loaded.mesh), level, loaded.projector.get());
      const MortarCoupling c(h.finest(), {"upper_interface"}, h.finest(), {"lower_interface"}, o);
      expect_exact_flat_overlap(c, 1.0,
                                std::string("glued_blocks_3d ") + (recombine ? "hex" : "tet") + " N=" +
                                    std::to_string(n) + " M=" + std::to_string(m) + " level " + std::to_string(level));
    }
  const auto rigid = test::rigid_map(0.47, 0.31, {0.2, -0.1, 0.05});
  for (CellType t : {CellType::hex8, CellType::tet4})
    for (const auto& [ns, nm] : {std::array<int, 2>{28, 12}, std::array<int, 2>{12, 28}}) {
      const grid::Mesh slave = test::block_mesh(t, {ns, ns, 1}, {0, 0, -0.3}, {1, 1, 0}, rigid);
      const grid::Mesh master = test::block_mesh(t, {nm, nm, 1}, {0, 0, 0}, {1, 1, 0.4}, rigid);
      const MortarCoupling c(slave, {"zmax"}, master, {"zmin"}, o);
      expect_exact_flat_overlap(
          c, 1.0, std::string("rotated blocks ") + grid::name(t) + " " + std::to_string(ns) + ":" + std::to_string(nm));
    }
}

namespace {

// Concentric cylinder arcs (2D) / sectors (3D) of radius 1: slave r ≤ 1 with
// θ ∈ [0, π/2] (z ∈ [0,1]), master r ≥ 1 + gap over θ ∈ [0.3, 1.2]
// (z ∈ [0.1, 0.8]): exact overlap 0.9 (0.9·0.7). `twist` shears θ with z,
// which makes the quad faces of the slave warped.
MortarCoupling cylinder_coupling(CellType ts, int ns, int nm, double gap, double twist) {
  const int d = grid::cell_dimension(ts);
  const auto slave_map = [twist](const grid::Point& p) {
    return test::cylinder_map({p[0], p[1] + twist * p[2] * (p[1] - 0.1) * (1.5 - p[1]), p[2]});
  };
  const grid::Mesh slave =
      test::block_mesh(ts, {1, ns, d == 3 ? ns / 2 + 1 : 0}, {0.8, 0, 0}, {1.0, M_PI / 2, 1.0}, slave_map);
  const grid::Mesh master =
      test::block_mesh(ts, {1, nm, d == 3 ? nm / 2 : 0}, {1 + gap, 0.3, 0.1}, {1.2, 1.2, 0.8}, test::cylinder_map);
  MortarOptions o;
  o.search_distance = 0.05;
  return MortarCoupling(slave, {"xmax"}, master, {"xmin"}, o);
}

}  // namespace

TEST(TransferMortar, CurvedInterfaceConverges) {
  struct Case {
    CellType type;
    double twist;
    std::vector<int> ns;
  };
  const Case cases[] = {{CellType::quad4, 0.0, {8, 16, 32, 64}},
                        {CellType::hex8, 0.0, {6, 12, 24}},
                        {CellType::hex8, 0.4, {6, 12, 24}},
                        {CellType::tet4, 0.0, {6, 12, 24}}};
  const double gap = 0.01;
  for (const Case& cs : cases) {
    const int d = grid::cell_dimension(cs.type);
    const double exact = d == 2 ? 0.9 : 0.9 * 0.7;
    std::vector<double> area_error, gap_error;
    for (int ns : cs.ns) {
      const MortarCoupling c = cylinder_coupling(cs.type, ns, 3 * ns + 1, gap, cs.twist);
      const Checks r = check(c);
      // Exact by construction on any geometry: Σ_k M_pk = D_pp (dual),
      // and the weighted gap identity.
      EXPECT_LT(r.row_sum, 1e-12);
      EXPECT_LT(r.gap_identity, 1e-12);
      EXPECT_EQ(c.statistics().projection_failures, 0);
      area_error.push_back(std::fabs(sum_all(c.D()) - exact));
      double ge = 0;  // on covered nodes (warped faces: coverage carries quadrature error)
      for (int p = 0; p < c.n_slave_nodes(); ++p)
        if (c.coverage()[p] >= 1 - 1e-6) ge = std::max(ge, std::fabs(c.weighted_gap()[p] / c.d_diagonal()[p] - gap));
      gap_error.push_back(ge);
    }
    for (std::size_t k = 0; k < cs.ns.size(); ++k) {
      std::printf("[curved %s twist %.1f] n_s = %3d: |sum D - area| = %.3e", grid::name(cs.type), cs.twist, cs.ns[k],
                  area_error[k]);
      if (k > 0) std::printf(" (rate %.2f)", std::log2(area_error[k - 1] / area_error[k]));
      std::printf(", max |g/D - gap| = %.3e", gap_error[k]);
      if (k > 0) std::printf(" (rate %.2f)", std::log2(gap_error[k - 1] / gap_error[k]));
      std::printf("\n");
    }
    for (std::size_t k = 1; k < cs.ns.size(); ++k) {
      EXPECT_LT(area_error[k], area_error[k - 1]) << grid::name(cs.type);
      EXPECT_GT(std::log2(area_error[k - 1] / area_error[k]), 1.5) << grid::name(cs.type);
      EXPECT_LT(gap_error[k], gap_error[k - 1]) << grid::name(cs.type);
    }
  }
}

// Objectivity, which the large-deformation coupling on the current
// configuration relies on: moving both surfaces of a coupling by one rigid
// motion changes no D, M, weighted gap or coverage, and turns the normals
// and gap vectors with it. Curved and twisted faces, a master that has
// moved by a non-rigid displacement first (a deformed state), and a
// rotation out of the coordinate planes, so that the contact search's
// boxes and the clipping planes all change.
TEST(TransferMortar, ARigidMotionOfBothSurfacesChangesNoCoupling) {
  const test::MapFn rigid = test::rigid_map(0.7, -1.1, {0.3, -2.0, 5.0});
  const auto rotate = [](const grid::Point& v) {  // the linear part of `rigid`
    const double c = std::cos(0.7), s = std::sin(0.7), ct = std::cos(-1.1), st = std::sin(-1.1);
    const double x = c * v[0] - s * v[1], y = s * v[0] + c * v[1];
    return grid::Point{x, ct * y - st * v[2], st * y + ct * v[2]};
  };
  for (const CellType type : {CellType::hex8, CellType::tet4}) {
    const MortarCoupling reference = cylinder_coupling(type, 8, 13, 0.01, 0.4);
    Surface slave = reference.slave(), master = reference.master();
    for (grid::Point& x : master.x)  // a deformed master: a smooth non-rigid displacement
      x = {x[0] + 0.004 * std::sin(3 * x[2]), x[1] - 0.003 * x[0] * x[2], x[2] + 0.002 * x[1]};
    const MortarCoupling deformed(slave, master, reference.options());
    for (grid::Point& x : slave.x) x = rigid(x);
    for (grid::Point& x : master.x) x = rigid(x);
    const MortarCoupling moved(slave, master, deformed.options());
    ASSERT_GT(deformed.overlap_area(), 0.1);
    EXPECT_NEAR(moved.overlap_area(), deformed.overlap_area(), 1e-12);
    ASSERT_EQ(moved.D().nonZeros(), deformed.D().nonZeros());
    ASSERT_EQ(moved.M().nonZeros(), deformed.M().nonZeros());
    EXPECT_LT((moved.D() - deformed.D()).norm(), 1e-12 * deformed.D().norm()) << grid::name(type);
    EXPECT_LT((moved.M() - deformed.M()).norm(), 1e-12 * deformed.M().norm()) << grid::name(type);
    double scale = 0.0;
    for (double g : deformed.weighted_gap()) scale = std::max(scale, std::fabs(g));
    ASSERT_GT(scale, 0.0);
    for (int p = 0; p < deformed.n_slave_nodes(); ++p) {
      EXPECT_NEAR(moved.weighted_gap()[p], deformed.weighted_gap()[p], 1e-12 * scale) << p;
      EXPECT_NEAR(moved.coverage()[p], deformed.coverage()[p], 1e-12) << p;
      EXPECT_EQ(moved.has_multiplier()[p], deformed.has_multiplier()[p]) << p;
      const grid::Point n = rotate(deformed.normals()[p]), g = rotate(deformed.weighted_gap_vector()[p]);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(moved.normals()[p][k], n[k], 1e-12) << p;
        EXPECT_NEAR(moved.weighted_gap_vector()[p][k], g[k], 1e-12 * scale) << p;
      }
    }
    // The deformation itself changed the coupling (the test would not see a
    // coupling that ignores the coordinates).
    double change = 0.0;
    for (int p = 0; p < deformed.n_slave_nodes(); ++p)
      change = std::max(change, std::fabs(deformed.weighted_gap()[p] - reference.weighted_gap()[p]));
    EXPECT_GT(change, 1e-2 * scale) << grid::name(type);
  }
}

// constraint_directions() is the derivative of the weighted gaps: moving
// the slave surface by ε e changes g̃_p by −ε c_p·e (and moving the master
// by +ε c_p·e) at the fully covered nodes, checked by central differences
// of re-evaluated couplings on the curved, twisted, non-matching cylinder
// pair. The frozen direction D_pp n_p misses it where the faces are
// inclined to the slave normals (asserted: it is off there).
TEST(TransferMortar, ConstraintDirectionsAreTheDerivativeOfTheWeightedGaps) {
  const grid::Point e{0.6, -0.8, 0.3};
  const double eps = 1e-6;
  for (const CellType type : {CellType::hex8, CellType::tet4}) {
    const MortarCoupling c = cylinder_coupling(type, 16, 13, 0.01, 0.4);
    const auto shifted = [&](double s, bool slave_side) {
      Surface slave = c.slave(), master = c.master();
      for (grid::Point& x : slave_side ? slave.x : master.x)
        for (int k = 0; k < 3; ++k) x[k] += s * e[k];
      return MortarCoupling(slave, master, c.options());
    };
    for (const bool slave_side : {true, false}) {
      const MortarCoupling plus = shifted(eps, slave_side), minus = shifted(-eps, slave_side);
      int checked = 0;
      double worst = 0.0, frozen_worst = 0.0;
      for (int p = 0; p < c.n_slave_nodes(); ++p) {
        if (!c.has_multiplier()[p] || std::fabs(c.coverage()[p] - 1.0) > 1e-6 ||
            std::fabs(plus.coverage()[p] - 1.0) > 1e-6 || std::fabs(minus.coverage()[p] - 1.0) > 1e-6)
          continue;
        const double fd = (plus.weighted_gap()[p] - minus.weighted_gap()[p]) / (2 * eps);
        const grid::Point& cp = c.constraint_directions()[p];
        const grid::Point& np = c.normals()[p];
        const double sign = slave_side ? -1.0 : 1.0, dpp = c.d_diagonal()[p];
        const double predicted = sign * (cp[0] * e[0] + cp[1] * e[1] + cp[2] * e[2]);
        const double frozen = sign * dpp * (np[0] * e[0] + np[1] * e[1] + np[2] * e[2]);
        worst = std::max(worst, std::fabs(fd - predicted) / dpp);
        frozen_worst = std::max(frozen_worst, std::fabs(fd - frozen) / dpp);
        ++checked;
      }
      std::printf("%s, %s moved: %d nodes, |dg/de - c.e| / D_pp at most %.2e (frozen D_pp n.e: %.2e)\n",
                  grid::name(type), slave_side ? "slave" : "master", checked, worst, frozen_worst);
      EXPECT_GT(checked, 10);
      EXPECT_LT(worst, 2e-5) << grid::name(type);  // hex8: 5.7e-6 (segments of warped faces), tet4: 9e-8
      EXPECT_GT(frozen_worst, 1e-3) << grid::name(type);
    }
  }
}

namespace {

// Φ = Σ_p λ_p g̃_p of a re-evaluated coupling, and the surfaces moved by s·v
// (v: d values per slave node, then per master node).
struct Perturbed {
  const MortarCoupling& base;
  std::vector<double> lambda;
  std::vector<double> v;

  MortarCoupling at(double s) const {
    Surface slave = base.slave(), master = base.master();
    const int d = slave.dim, ns = slave.n_nodes();
    for (int i = 0; i < ns; ++i)
      for (int c = 0; c < d; ++c) slave.x[i][c] += s * v[d * i + c];
    for (int k = 0; k < master.n_nodes(); ++k)
      for (int c = 0; c < d; ++c) master.x[k][c] += s * v[d * (ns + k) + c];
    return MortarCoupling(slave, master, base.options());
  }
  double phi(const MortarCoupling& c) const {
    double sum = 0.0;
    for (int p = 0; p < c.n_slave_nodes(); ++p) sum += lambda[p] * c.weighted_gap()[p];
    return sum;
  }
};

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// dΦ/ds and d²Φ/ds² along v by central differences (ε = 1e-4) of
// re-evaluated couplings, and the same from the derivatives at s = 0.
struct Directional {
  double first, second, grad_v, vHv;
};

Directional directional(const Perturbed& p, const WeightedGapDerivatives& dv) {
  const double eps = 1e-4;
  const MortarCoupling plus = p.at(eps), minus = p.at(-eps);
  const double f0 = p.phi(p.base), fp = p.phi(plus), fm = p.phi(minus);
  const Eigen::Map<const Eigen::VectorXd> v(p.v.data(), static_cast<long>(p.v.size()));
  return {(fp - fm) / (2 * eps), (fp - 2 * f0 + fm) / (eps * eps), dot(dv.gradient, p.v), v.dot(dv.hessian * v)};
}

// λ smooth and positive on the fully covered nodes (so that every point with
// λ_r φ_r ≠ 0 lies on a fully covered face), zero elsewhere; v random.
Perturbed perturbation(const MortarCoupling& c, unsigned seed) {
  Perturbed p{c, {}, {}};
  for (int i = 0; i < c.n_slave_nodes(); ++i) {
    const grid::Point& x = c.slave().x[i];
    p.lambda.push_back(c.has_multiplier()[i] && std::fabs(c.coverage()[i] - 1.0) < 1e-9
                           ? 1.0 + 0.5 * std::sin(3 * x[0]) * std::cos(2 * x[1] + x[2])
                           : 0.0);
  }
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int d = c.slave().dim;
  p.v.resize(static_cast<std::size_t>(c.n_slave_nodes() + c.n_master_nodes()) * d);
  for (double& x : p.v) x = u(gen);
  return p;
}

}  // namespace

// The derivatives of Φ = Σ λ_p g̃_p (detail/gap_derivatives.hh) against
// central differences of re-evaluated couplings, along random motions of
// every slave and master node:
//  * on a closed, flat, non-matching, tilted interface (tri3 / tri3 and
//    tri3 / quad4 faces; the slave's rim kept or removed) the gradient and the second directional derivative
//    vᵀ∇²Φ v are exact, as the header says (every neglected term multiplies
//    the gap, a normal's change normal to itself or a jump of the master
//    normal), so they agree to the differences' own error;
//  * on the curved, twisted cylinder pair 0.01 apart they are not: the
//    gradient misses the normals' rotation times the gap (8e-4 of it on
//    tri3, 2 % on the warped quads, whose dual basis also moves), the
//    Hessian the master's curvature, which on faceted surfaces sits at the
//    master edges (measured: 22 % and 34 % of vᵀ∇²Φ v). Asserted loosely:
//    a sign or a factor lost would fail it.
TEST(TransferMortar, WeightedGapDerivativesAreExactOnAClosedInterface) {
  for (const auto& [ts, tm, boundary] : {std::tuple{CellType::tet4, CellType::tet4, SurfaceBoundary::keep},
                                         std::tuple{CellType::tet4, CellType::hex8, SurfaceBoundary::keep},
                                         std::tuple{CellType::tet4, CellType::tet4, SurfaceBoundary::remove}}) {
    MortarOptions o;
    o.keep_integration_points = true;
    o.boundary = boundary;
    const Flat f = flat_interface(ts, tm, 4, 13, {-0.07, -0.11, 0}, {1.09, 1.05, 0}, 0.0);
    const MortarCoupling c(f.slave, f.slave_side, f.master, f.master_side, o);
    const Perturbed p = perturbation(c, 7);
    const WeightedGapDerivatives dv = c.weighted_gap_derivatives(p.lambda);
    const auto [first, second, grad_v, vHv] = directional(p, dv);
    std::printf("%s/%s closed, rim %s: dPhi/ds %.10e (AD %.10e), d2Phi/ds2 %.8e (AD %.8e)\n", grid::name(ts),
                grid::name(tm), boundary == SurfaceBoundary::keep ? "kept" : "removed", first, grad_v, second, vHv);
    EXPECT_NEAR(grad_v, first, 1e-6 * std::fabs(first));
    EXPECT_NEAR(vHv, second, 1e-5 * std::fabs(second));
    // Symmetric, and a rigid translation of both surfaces changes nothing.
    const Matrix Ht = dv.hessian.transpose();
    EXPECT_LT((dv.hessian - Ht).norm(), 1e-12 * dv.hessian.norm());
    Eigen::VectorXd shift = Eigen::VectorXd::Zero(static_cast<long>(p.v.size()));
    for (long i = 0; i < shift.size(); i += 3) shift[i] = 0.3, shift[i + 1] = -0.5, shift[i + 2] = 0.8;
    EXPECT_LT((dv.hessian * shift).norm(), 1e-12 * dv.hessian.norm() * shift.norm());
  }
  for (const CellType type : {CellType::tet4, CellType::hex8}) {
    const MortarCoupling c0 = cylinder_coupling(type, 16, 13, 0.01, 0.4);
    const MortarCoupling c(c0.slave(), c0.master(), [&] {
      MortarOptions oc = c0.options();
      oc.keep_integration_points = true;
      return oc;
    }());
    const Perturbed p = perturbation(c, 11);
    const WeightedGapDerivatives dv = c.weighted_gap_derivatives(p.lambda);
    const auto [first, second, grad_v, vHv] = directional(p, dv);
    std::printf("%s cylinders 0.01 apart: dPhi/ds %.10e (AD %.10e), d2Phi/ds2 %.8e (AD %.8e)\n", grid::name(type),
                first, grad_v, second, vHv);
    EXPECT_NEAR(grad_v, first, (type == CellType::tet4 ? 2e-3 : 3e-2) * std::fabs(first));
    EXPECT_NEAR(vHv, second, 0.4 * std::fabs(second));
  }
}

TEST(TransferMortar, RejectsBadInput) {
  const grid::Mesh a = test::block_mesh(CellType::quad4, {2, 2, 0}, {0, 0, 0}, {1, 1, 0});
  const grid::Mesh b = test::block_mesh(CellType::hex8, {2, 2, 1}, {0, 0, 1}, {1, 1, 2});
  EXPECT_THROW(MortarCoupling(a, {"ymax"}, b, {"zmin"}), std::invalid_argument);
  EXPECT_THROW(MortarCoupling(a, {"top"}, a, {"ymin"}), std::runtime_error);
  MortarOptions o;
  o.quadrature_order = 0;
  EXPECT_THROW(MortarCoupling(b, {"zmax"}, b, {"zmin"}, o), std::invalid_argument);
}

TEST(TransferMortar, NoCouplingBeyondSearchDistance) {
  const Flat f = flat_interface(CellType::hex8, CellType::hex8, 4, 13, {-0.07, -0.11, 0}, {1.09, 1.05, 0}, 0.5);
  MortarOptions o;
  o.search_distance = 0.1;
  const MortarCoupling c(f.slave, f.slave_side, f.master, f.master_side, o);
  EXPECT_EQ(c.M().nonZeros(), 0);
  EXPECT_EQ(c.overlap_area(), 0.0);
}

// The search looks along the slave normals: a search distance much larger
// than the faces finds the master across a gap of that size, but does not
// widen the slave boxes sideways (an isotropic box of 20 face sizes found
// hundreds of candidates per slave face).
TEST(TransferMortar, SearchIsANormalPrism) {
  const Flat f = flat_interface(CellType::hex8, CellType::hex8, 8, 13, {-0.07, -0.11, 0}, {1.09, 1.05, 0}, 0.5);
  MortarOptions o;
  o.search_distance = 0.45;
  EXPECT_EQ(MortarCoupling(f.slave, f.slave_side, f.master, f.master_side, o).overlap_area(), 0.0);
  o.search_distance = 2.5;  // 20 slave faces wide
  const MortarCoupling c(f.slave, f.slave_side, f.master, f.master_side, o);
  EXPECT_NEAR(c.overlap_area(), f.overlap, 1e-12);
  // The interface is tilted (by 0.47 and 0.31 rad), so the axis-aligned box
  // of a prism is wider than the face by about 2.5 sin(tilt) — still a
  // fraction of the isotropic box, which holds every master face.
  const long isotropic = static_cast<long>(candidate_pairs(c.slave(), c.master(), 2.5).size());
  EXPECT_EQ(isotropic, static_cast<long>(c.slave().n_faces()) * c.master().n_faces());
  EXPECT_LT(c.statistics().candidate_pairs, isotropic / 3) << c.summary();
  EXPECT_NEAR(c.weighted_gap()[0] / c.d_diagonal()[0], 0.5, 1e-12);
}

TEST(TransferMortar, TimingGrowsLinearly) {
  // Flat quad4 slave (n x n) against a tri3 master 3.1 times coarser, both
  // slightly rotated against each other by their node positions.
  std::vector<double> seconds, faces;
  for (int n : {48, 96, 192}) {
    const int m = static_cast<int>(n / 3.1) + 1;
    Surface s = test::flat_surface(grid::FacetType::quad4, n, n, 0, 1, 0, 1, 0.0, true);
    Surface t = test::flat_surface(grid::FacetType::tri3, m, m, -0.03, 1.04, -0.02, 1.05, 0.001, false);
    MortarOptions o;  // search distance: the default, the slave face diameter
    const auto t0 = std::chrono::steady_clock::now();
    const MortarCoupling c(s, t, o);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& st = c.statistics();
    std::printf(
        "[timing] slave %6d quads, master %6d tris: %7ld pairs, %7ld segments, build %.3f s "
        "(search %.3f s, integration %.3f s), %.2f us per slave face\n",
        s.n_faces(), t.n_faces(), st.candidate_pairs, st.segments, sec, st.search_seconds, st.integration_seconds,
        1e6 * sec / s.n_faces());
    EXPECT_NEAR(sum_all(c.D()), 1.0, 1e-11);
    if (n == 192) std::printf("%s\n", c.summary().c_str());
    seconds.push_back(sec);
    faces.push_back(s.n_faces() + t.n_faces());
  }
  // 16x the faces: allow for noise on a shared machine, but not quadratic growth.
  EXPECT_LT(seconds[2] / seconds[0], 3.0 * faces[2] / faces[0]);
}

TEST(TransferMortar, NoMultiplierBeyondSearchDistance) {
  // A flat slave under a finer curved master, the paraboloid z = (x² + y²)/2
  // (the sphere-on-block example with the roles swapped): the search
  // distance cuts the master off above the slave faces around r ≈ 0.45, so
  // these are covered only in part. Rows of slave nodes covered by slivers
  // there have tiny D_pp and huge, alternating M_pk / D_pp; they must carry
  // no multiplier (their gap exceeds the search distance), and every row
  // that does stay must be a bounded combination of master values.
  const grid::Mesh slave = test::block_mesh(CellType::tet4, {8, 8, 2}, {-1, -1, -0.5}, {1, 1, 0});
  const grid::Mesh master =
      test::block_mesh(CellType::tet4, {19, 19, 2}, {-1, -1, 0}, {1, 1, 0.5}, [](const grid::Point& p) {
        return grid::Point{p[0], p[1], p[2] + 0.5 * (p[0] * p[0] + p[1] * p[1])};
      });
  MortarOptions o;
  o.search_distance = 0.1;
  const MortarCoupling c(slave, {"zmax"}, master, {"zmin"}, o);
  double worst_kept = 0, worst_dropped = 0;
  int kept = 0;
  for (int p = 0; p < c.n_slave_nodes(); ++p) {
    if (!(c.d_diagonal()[p] > 0)) continue;
    double s = 0;
    for (Matrix::InnerIterator it(c.M(), p); it; ++it) s += std::fabs(it.value());
    s /= c.d_diagonal()[p];
    if (c.has_multiplier()[p]) {
      ++kept;
      worst_kept = std::max(worst_kept, s);
      EXPECT_LE(c.weighted_gap()[p] / c.d_diagonal()[p], o.search_distance) << "slave node " << p;
    } else {
      worst_dropped = std::max(worst_dropped, s);
      EXPECT_GT(c.weighted_gap()[p] / c.d_diagonal()[p], o.search_distance) << "slave node " << p;
    }
  }
  std::printf(
      "flat slave, curved master: %d rows kept (max sum|M|/D %.2f), %ld beyond the search distance "
      "(max sum|M|/D %.2f)\n",
      kept, worst_kept, c.statistics().distant_nodes, worst_dropped);
  EXPECT_GT(kept, 0);
  EXPECT_GT(c.statistics().distant_nodes, 0);
  // Dual basis on a fully covered tri3 face: ∫|φ_p| / ∫φ_p N_p ≈ 1.6; a
  // little more where the slave face is covered only in part.
  EXPECT_LT(worst_kept, 3.0);
}
