// Tests of grid/refinement: counts, exact prolongation of linear functions,
// volume conservation, orientation, Bey's shape classes for tetrahedra over
// five levels, consistent facet refinement, and projection onto curved CAD.
#include <gtest/gtest.h>
#include <unistd.h>  // getpid

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "grid/gmsh_reader.hh"
#include "grid/mesh_geometry.hh"
#include "grid/reference_element.hh"
#include "grid/refinement.hh"
#include "grid/topology.hh"

using namespace cmg::grid;

namespace {

/// The cube files' DefineConstant N (the other files declare only h: the
/// reader refuses parameters a file does not declare).
std::map<std::string, double> n_parameter(const std::string& file, double n) {
  if (file.rfind("cube", 0) == 0) return {{"N", n}};
  return {};
}

std::string data(const std::string& f) { return std::string(CONTACTMG_DATA_DIR) + "/" + f; }

double linear(const Point& x) { return 1.0 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2]; }

Eigen::VectorXd sample(const Mesh& m, double (*f)(const Point&)) {
  Eigen::VectorXd v(m.n_nodes());
  for (int i = 0; i < m.n_nodes(); ++i) v[i] = f(m.nodes[i]);
  return v;
}

double total_volume(const Mesh& m) {
  double v = 0.0;
  for (int c = 0; c < m.n_cells(); ++c) v += cell_volume(m, c);
  return v;
}

void expect_positive(const Mesh& m, const std::string& what) {
  double det[8];
  int bad = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    corner_jacobian_determinants(m, c, det);
    for (int k = 0; k < nodes_per_cell(m.cell_type); ++k) bad += det[k] <= 0.0;
  }
  EXPECT_EQ(bad, 0) << what;
}

Point sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Point cross(const Point& a, const Point& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Point& a) { return std::sqrt(dot(a, a)); }

// Every facet is a face of a cell (throws otherwise) with its normal pointing
// out of that cell.
void expect_facets_outward(const Mesh& m) {
  const FacetCells fc = match_facets_to_cells(m);
  int bad = 0;
  for (int f = 0; f < m.n_facets(); ++f) {
    const Point& a = m.nodes[m.facet_node(f, 0)];
    const Point& b = m.nodes[m.facet_node(f, 1)];
    Point n = m.dim == 2 ? Point{b[1] - a[1], a[0] - b[0], 0.0} : cross(sub(b, a), sub(m.nodes[m.facet_node(f, 2)], a));
    Point centre{0, 0, 0};
    for (int k = 0; k < nodes_per_cell(m.cell_type); ++k)
      for (int j = 0; j < 3; ++j) centre[j] += m.nodes[m.cell_node(fc.cell[f], k)][j] / nodes_per_cell(m.cell_type);
    bad += dot(n, sub(a, centre)) <= 0.0;
  }
  EXPECT_EQ(bad, 0);
}

struct TetShape {
  double min_dihedral, aspect;
};

TetShape tet_shape(const Mesh& m, int c) {
  Point x[4];
  for (int k = 0; k < 4; ++k) x[k] = m.nodes[m.cell_node(c, k)];
  int fn[3];
  Point n[4];
  double area = 0.0;
  for (int f = 0; f < 4; ++f) {
    cell_facet(CellType::tet4, f, fn);
    n[f] = cross(sub(x[fn[1]], x[fn[0]]), sub(x[fn[2]], x[fn[0]]));
    area += 0.5 * norm(n[f]);
  }
  double min_angle = M_PI, lmax = 0.0;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) {
      min_angle = std::min(min_angle, M_PI - std::acos(dot(n[a], n[b]) / (norm(n[a]) * norm(n[b]))));
      lmax = std::max(lmax, norm(sub(x[a], x[b])));
    }
  const double inradius = 3.0 * cell_volume(m, c) / area;
  return {min_angle, lmax / (2.0 * std::sqrt(6.0) * inradius)};  // 1 for the regular tet
}

// Similarity class of a tet: its sorted edge lengths scaled by the longest.
std::array<long, 6> shape_class(const Mesh& m, int c) {
  std::array<double, 6> l;
  for (int e = 0; e < 6; ++e) {
    const auto ed = cell_edge(CellType::tet4, e);
    l[e] = norm(sub(m.nodes[m.cell_node(c, ed[0])], m.nodes[m.cell_node(c, ed[1])]));
  }
  std::sort(l.begin(), l.end());
  std::array<long, 6> key;
  for (int e = 0; e < 6; ++e) key[e] = std::lround(1e8 * l[e] / l[5]);
  return key;
}

void check_refinement(const Mesh& coarse, const RefinedMesh& r, int children) {
  const Mesh& fine = r.mesh;
  EXPECT_EQ(fine.n_cells(), children * coarse.n_cells());
  EXPECT_EQ(fine.n_facets(), (coarse.dim == 2 ? 2 : 4) * coarse.n_facets());
  const EdgeNumbering E = number_edges(coarse);
  int expected = coarse.n_nodes() + E.n_edges();
  if (coarse.cell_type == CellType::quad4) expected += coarse.n_cells();
  if (coarse.cell_type == CellType::hex8) expected += number_quad_faces(coarse).n_faces() + coarse.n_cells();
  EXPECT_EQ(fine.n_nodes(), expected);
  ASSERT_EQ(r.prolongation.rows(), fine.n_nodes());
  ASSERT_EQ(r.prolongation.cols(), coarse.n_nodes());
  // Coarse nodes keep their numbers and positions.
  for (int v = 0; v < coarse.n_nodes(); ++v) {
    EXPECT_EQ(r.prolongation.coeff(v, v), 1.0);
    EXPECT_EQ(fine.nodes[v], coarse.nodes[v]);
  }
  const Eigen::VectorXd ones = r.prolongation * Eigen::VectorXd::Ones(coarse.n_nodes());
  EXPECT_LT((ones.array() - 1.0).abs().maxCoeff(), 1e-15);
  EXPECT_NEAR(total_volume(fine), total_volume(coarse), 1e-12 * total_volume(coarse));
  for (int c = 0; c < fine.n_cells(); ++c) EXPECT_EQ(fine.cell_material[c], coarse.cell_material[c / children]);
  for (int f = 0; f < fine.n_facets(); ++f)
    EXPECT_EQ(fine.facet_tag[f], coarse.facet_tag[f / (fine.n_facets() / coarse.n_facets())]);
  EXPECT_NO_THROW(validate_mesh(fine));
  expect_positive(fine, coarse.source);
  expect_facets_outward(fine);
}

}  // namespace

class RefineFlat : public ::testing::TestWithParam<std::tuple<const char*, int>> {};

TEST_P(RefineFlat, CountsLinearReproductionVolumeOrientation) {
  const auto [file, children] = GetParam();
  LoadedMesh lm = load_mesh(data(file), {.mesh_size = 0.0, .verbosity = 0, .parameters = n_parameter(file, 3)});
  Mesh m = lm.mesh;
  for (int level = 1; level <= 3; ++level) {
    // Flat geometry: projecting must not move anything off the planes/lines.
    RefinedMesh r = refine_uniformly(m, lm.projector.get());
    check_refinement(m, r, children);
    const Eigen::VectorXd err = r.prolongation * sample(m, linear) - sample(r.mesh, linear);
    EXPECT_LT(err.lpNorm<Eigen::Infinity>(), 1e-12) << file << " level " << level;
    m = std::move(r.mesh);
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, RefineFlat,
                         ::testing::Values(std::make_tuple("square.geo", 4), std::make_tuple("square_quad.geo", 4),
                                           std::make_tuple("lshape.geo", 4), std::make_tuple("cube.geo", 8),
                                           std::make_tuple("cube_hex.geo", 8)),
                         [](const auto& info) {
                           std::string n = std::get<0>(info.param);
                           std::replace(n.begin(), n.end(), '.', '_');
                           return n;
                         });

TEST(Refinement, ProlongationWeights) {
  LoadedMesh lm = load_mesh(data("cube_hex.geo"), {.parameters = {{"N", 1}}});
  ASSERT_EQ(lm.mesh.n_cells(), 1);
  RefinedMesh r = refine_uniformly(lm.mesh);
  EXPECT_EQ(r.mesh.n_nodes(), 27);
  EXPECT_EQ(r.prolongation.nonZeros(), 8 + 2 * 12 + 4 * 6 + 8);
  const Point centre = r.mesh.nodes[26];
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(centre[j], 0.5, 1e-15);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(r.prolongation.coeff(26, k), 0.125);
  // Trilinear functions are reproduced too on hexes.
  auto trilinear = [](const Point& x) { return x[0] * x[1] * x[2] + x[0] * x[1] - x[2]; };
  for (int v = 0; v < 27; ++v) {
    double pv = 0.0;
    for (int k = 0; k < 8; ++k) pv += r.prolongation.coeff(v, k) * trilinear(lm.mesh.nodes[k]);
    EXPECT_NEAR(pv, trilinear(r.mesh.nodes[v]), 1e-15);
  }
}

// Bey (1995): at most three similarity classes per coarse tetrahedron, so the
// minimum dihedral angle and the aspect ratio are the same on every level.
TEST(Refinement, BeyKeepsShapeClassesOverFiveLevels) {
  LoadedMesh lm = load_mesh(data("cube.geo"), {.parameters = {{"N", 1}}});
  Mesh m = lm.mesh;
  ASSERT_EQ(m.n_cells(), 6);
  double angle1 = 0, aspect1 = 0;
  std::set<std::array<long, 6>> classes1;
  for (int level = 1; level <= 5; ++level) {
    m = refine_uniformly(m, nullptr, TetRefinement::bey).mesh;
    double min_angle = M_PI, max_aspect = 0.0;
    std::set<std::array<long, 6>> classes;
    for (int c = 0; c < m.n_cells(); ++c) {
      const TetShape s = tet_shape(m, c);
      min_angle = std::min(min_angle, s.min_dihedral);
      max_aspect = std::max(max_aspect, s.aspect);
      classes.insert(shape_class(m, c));
    }
    expect_positive(m, "Bey level " + std::to_string(level));
    if (level == 1) {
      angle1 = min_angle, aspect1 = max_aspect, classes1 = classes;
      EXPECT_LE(classes.size(), 3u * 6u);
    } else {
      EXPECT_NEAR(min_angle, angle1, 1e-10) << "level " << level;
      EXPECT_NEAR(max_aspect, aspect1, 1e-8) << "level " << level;
      EXPECT_EQ(classes, classes1) << "level " << level;
    }
  }
  EXPECT_EQ(m.n_cells(), 6 * 32768);
}

TEST(Refinement, SphereBoundaryStaysOnSphere) {
  LoadedMesh lm = load_mesh(data("eighth_sphere.geo"));
  ASSERT_TRUE(lm.projector);
  const int curved = lm.mesh.boundary_names.at("curved");
  const int x0 = lm.mesh.boundary_names.at("x0"), y0 = lm.mesh.boundary_names.at("y0"),
            z0 = lm.mesh.boundary_names.at("z0");
  Mesh m = lm.mesh;
  for (int level = 1; level <= 3; ++level) {
    m = refine_uniformly(m, lm.projector.get()).mesh;
    double max_dev = 0.0, max_flat = 0.0;
    for (int f = 0; f < m.n_facets(); ++f)
      for (int k = 0; k < 3; ++k) {
        const Point& x = m.nodes[m.facet_node(f, k)];
        if (m.facet_tag[f] == curved) max_dev = std::max(max_dev, std::abs(norm(x) - 1.0));
        if (m.facet_tag[f] == x0) max_flat = std::max(max_flat, std::abs(x[0]));
        if (m.facet_tag[f] == y0) max_flat = std::max(max_flat, std::abs(x[1]));
        if (m.facet_tag[f] == z0) max_flat = std::max(max_flat, std::abs(x[2]));
      }
    EXPECT_LT(max_dev, 1e-8) << "level " << level;
    EXPECT_LT(max_flat, 1e-12) << "level " << level;
    EXPECT_NO_THROW(validate_mesh(m));
  }
  // The volume converges to pi/6 from below (inscribed polyhedra).
  EXPECT_NEAR(total_volume(m), M_PI / 6.0, 5e-3);
  EXPECT_LT(total_volume(m), M_PI / 6.0);
}

TEST(Refinement, WithoutProjectorSphereStaysPolyhedral) {
  LoadedMesh lm = load_mesh(data("eighth_sphere.geo"));
  const RefinedMesh r = refine_uniformly(lm.mesh);
  EXPECT_NEAR(total_volume(r.mesh), total_volume(lm.mesh), 1e-12);
}

TEST(Refinement, HalfDiscArcStaysOnCircle) {
  LoadedMesh lm = load_mesh(data("halfdisc.geo"));
  const int curved = lm.mesh.boundary_names.at("curved");
  Mesh m = lm.mesh;
  for (int level = 1; level <= 3; ++level) {
    m = refine_uniformly(m, lm.projector.get()).mesh;
    double max_dev = 0.0;
    for (int f = 0; f < m.n_facets(); ++f)
      for (int k = 0; k < 2; ++k) {
        const Point& x = m.nodes[m.facet_node(f, k)];
        if (m.facet_tag[f] == curved) max_dev = std::max(max_dev, std::abs(norm(sub(x, {0, 1, 0})) - 1.0));
      }
    EXPECT_LT(max_dev, 1e-8);
    expect_positive(m, "halfdisc");
  }
}

namespace {

// A .geo in this process's own scratch directory (parallel CTest runs).
std::string scratch_geo(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("contactmg_test_refinement_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / name;
  std::ofstream(file) << text;
  return file.string();
}

// (-1,1)^2 as one quad (recombine) or two triangles, in gmsh's built-in
// kernel (no SetFactory: what most users' files are) or OpenCASCADE.
std::string square_geo(bool occ, bool quads) {
  std::string s = occ ? "SetFactory(\"OpenCASCADE\");\n" : "";
  s += "Point(1) = {-1, -1, 0}; Point(2) = {1, -1, 0}; Point(3) = {1, 1, 0}; Point(4) = {-1, 1, 0};\n"
       "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
       "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
       "Transfinite Curve{1, 2, 3, 4} = 2; Transfinite Surface{1};\n";
  if (quads) s += "Recombine Surface{1};\n";
  s += "Physical Curve(\"boundary\", 1) = {1, 2, 3, 4};\nPhysical Surface(\"body\", 1) = {1};\n";
  return scratch_geo(std::string("square_") + (occ ? "occ" : "builtin") + (quads ? "_quad" : "_tri") + ".geo", s);
}

// Every coordinate of every node is k * 2^(1-level) exactly (the grid lines of
// (-1,1)^2 after `level` halvings).
void expect_on_grid_lines(const Mesh& m, int level) {
  const double scale = std::ldexp(1.0, level - 1);
  int off = 0;
  for (const Point& x : m.nodes)
    for (int j = 0; j < 2; ++j)
      if (std::nearbyint(x[j] * scale) != x[j] * scale && off++ < 5)
        ADD_FAILURE() << "level " << level << ": coordinate " << j << " = " << x[j] << " is off the grid line by "
                      << x[j] - std::nearbyint(x[j] * scale) / scale;
  EXPECT_EQ(off, 0) << "level " << level << ": coordinates off the grid lines";
}

}  // namespace

// The built-in kernel's closest point on a line is iterative (~1e-10 off):
// projected, the node at x = 0 of the refined square sat at x = -2.4e-10 and
// interior nodes inherited such errors. Straight edges are not projected, so
// every node stays exactly where midpoint refinement puts it, on every level
// up to 10 (1,048,576 quads).
TEST(Refinement, BuiltInKernelSquareKeepsEveryNodeOnTheGridLines) {
  LoadedMesh lm = load_mesh(square_geo(false, true));
  ASSERT_TRUE(lm.projector);
  ASSERT_EQ(lm.mesh.n_cells(), 1);
  Mesh m = lm.mesh;
  for (int level = 1; level <= 10; ++level) {
    m = refine_uniformly(m, lm.projector.get()).mesh;
    expect_on_grid_lines(m, level);
  }
  EXPECT_EQ(m.n_nodes(), 1025 * 1025);
}

// Both kernels, triangles: identical fine meshes (node for node).
TEST(Refinement, BuiltInAndOpenCascadeKernelsGiveTheSameRefinedSquare) {
  LoadedMesh a = load_mesh(square_geo(false, false)), b = load_mesh(square_geo(true, false));
  Mesh ma = a.mesh, mb = b.mesh;
  ASSERT_EQ(ma.nodes, mb.nodes);
  ASSERT_EQ(ma.cells, mb.cells);
  for (int level = 1; level <= 6; ++level) {
    ma = refine_uniformly(ma, a.projector.get()).mesh;
    mb = refine_uniformly(mb, b.projector.get()).mesh;
    expect_on_grid_lines(ma, level);
    EXPECT_EQ(ma.nodes, mb.nodes) << "level " << level;
  }
}

// A curved built-in entity is still projected (onto the circle), while the
// straight edge y = 1 and the plane keep the midpoints exactly.
TEST(Refinement, BuiltInKernelHalfDiscArcProjectedFlatEdgeExact) {
  const std::string geo =
      scratch_geo("halfdisc_builtin.geo",
                  "Point(1) = {0, 1, 0, 0.3}; Point(2) = {-1, 1, 0, 0.3}; Point(3) = {0, 0, 0, 0.3};"
                  "Point(4) = {1, 1, 0, 0.3};\nCircle(1) = {2, 1, 3}; Circle(2) = {3, 1, 4};"
                  "Line(3) = {4, 2};\nCurve Loop(1) = {1, 2, 3}; Plane Surface(1) = {1};\n"
                  "Physical Curve(\"curved\", 1) = {1, 2}; Physical Curve(\"flat\", 2) = {3};\n"
                  "Physical Surface(\"body\", 1) = {1};\n");
  LoadedMesh lm = load_mesh(geo);
  const int curved = lm.mesh.boundary_names.at("curved"), flat = lm.mesh.boundary_names.at("flat");
  Mesh m = lm.mesh;
  for (int level = 1; level <= 3; ++level) {
    m = refine_uniformly(m, lm.projector.get()).mesh;
    double max_dev = 0.0, max_flat = 0.0;
    for (int f = 0; f < m.n_facets(); ++f)
      for (int k = 0; k < 2; ++k) {
        const Point& x = m.nodes[m.facet_node(f, k)];
        if (m.facet_tag[f] == curved) max_dev = std::max(max_dev, std::abs(norm(sub(x, {0, 1, 0})) - 1.0));
        if (m.facet_tag[f] == flat) max_flat = std::max(max_flat, std::abs(x[1] - 1.0));
      }
    EXPECT_LT(max_dev, 1e-8) << "level " << level;
    EXPECT_EQ(max_flat, 0.0) << "level " << level;
    expect_positive(m, "halfdisc_builtin");
  }
}

TEST(Refinement, FacetEntitiesInherited) {
  LoadedMesh lm = load_mesh(data("cube.geo"), {.parameters = {{"N", 2}}});
  const RefinedMesh r = refine_uniformly(lm.mesh, lm.projector.get());
  ASSERT_EQ(r.mesh.facet_entity.size(), size_t(r.mesh.n_facets()));
  for (int f = 0; f < r.mesh.n_facets(); ++f) {
    EXPECT_EQ(r.mesh.facet_entity[f].dim, lm.mesh.facet_entity[f / 4].dim);
    EXPECT_EQ(r.mesh.facet_entity[f].tag, lm.mesh.facet_entity[f / 4].tag);
  }
}

// Timing of refinement up to 1.6e6 tets (CMG_TIMING_LEVELS=5: 1.3e7): run
// with --gtest_also_run_disabled_tests.
TEST(Refinement, DISABLED_TimingLargeTetMesh) {
  LoadedMesh lm = load_mesh(data("cube.geo"), {.parameters = {{"N", 4}}});
  Mesh m = lm.mesh;
  const char* env = std::getenv("CMG_TIMING_LEVELS");
  const int levels = env ? std::atoi(env) : 4;
  for (int level = 1; level <= levels; ++level) {
    const auto t0 = std::chrono::steady_clock::now();
    RefinedMesh r = refine_uniformly(m, lm.projector.get());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("level %d: %d cells, %d nodes, refine %.3f s\n", level, r.mesh.n_cells(), r.mesh.n_nodes(), s);
    m = std::move(r.mesh);
  }
}

// The shortest-diagonal rule: shapes stay bounded over five levels too (on
// the unit cube and on an unstructured sphere octant) and every child is
// positively oriented.
TEST(Refinement, ShortestDiagonalKeepsShapesBounded) {
  for (const char* file : {"cube.geo", "eighth_sphere.geo"}) {
    LoadedMesh lm = load_mesh(data(file), {.mesh_size = 0.5, .parameters = n_parameter(file, 1)});
    Mesh m = lm.mesh;
    double angle1 = 0, aspect1 = 0;
    for (int level = 1; level <= (std::string(file) == "cube.geo" ? 5 : 3); ++level) {
      m = refine_uniformly(m, nullptr, TetRefinement::shortest_diagonal).mesh;
      double min_angle = M_PI, max_aspect = 0.0;
      for (int c = 0; c < m.n_cells(); ++c) {
        const TetShape s = tet_shape(m, c);
        min_angle = std::min(min_angle, s.min_dihedral);
        max_aspect = std::max(max_aspect, s.aspect);
      }
      expect_positive(m, std::string(file) + " shortest-diagonal level " + std::to_string(level));
      if (level == 1) {
        angle1 = min_angle, aspect1 = max_aspect;
      } else {
        EXPECT_GE(min_angle, angle1 - 1e-10) << file << " level " << level;
        EXPECT_LE(max_aspect, aspect1 + 1e-8) << file << " level " << level;
      }
    }
  }
}
