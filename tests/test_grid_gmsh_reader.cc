// Tests of grid/gmsh_reader: the shipped meshes (types, physical names,
// outward facets), options (mesh size, ONELAB parameters), .msh round trip,
// projector behaviour across loads, and the error cases — each must throw
// with the file name in the message.
#include <gtest/gtest.h>
#include <unistd.h>  // getpid

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <tuple>

#include "grid/gmsh_reader.hh"
#include "grid/mesh_geometry.hh"
#include "grid/topology.hh"

using namespace cmg::grid;

namespace {

std::string data(const std::string& f) { return std::string(CONTACTMG_DATA_DIR) + "/" + f; }

/// One folder per process (CTest runs the tests of this file in parallel),
/// removed when the process ends.
struct ScratchFolder {
  std::filesystem::path dir;
  ~ScratchFolder() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};
ScratchFolder scratch_folder;

std::string scratch(const std::string& f) {
  if (scratch_folder.dir.empty()) {
    scratch_folder.dir =
        std::filesystem::path(CONTACTMG_BINARY_DIR) / ("test_grid_scratch_" + std::to_string(::getpid()));
    std::filesystem::create_directories(scratch_folder.dir);
  }
  return (scratch_folder.dir / f).string();
}

// Expect load_mesh(path) to throw a runtime_error whose message contains the
// path and `what`.
void expect_load_error(const std::string& path, const std::string& what) {
  try {
    load_mesh(path);
    ADD_FAILURE() << "no exception for " << path;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// A .msh 4.1 file with the given 2D elements (gmsh type, node tags) on the
// nodes (0,0), (1,0), (1,1), (0,1), (2,0).
std::string msh_2d(int type, const std::vector<std::vector<int>>& elements, int type2 = 0,
                   const std::vector<std::vector<int>>& elements2 = {}) {
  std::ostringstream s;
  s << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n1 0 0 0 2 1 0 0 0\n"
       "$EndEntities\n$Nodes\n1 5 1 5\n2 1 0 5\n1\n2\n3\n4\n5\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
       "2 0 0\n$EndNodes\n$Elements\n";
  const size_t n = elements.size() + elements2.size();
  s << (elements2.empty() ? 1 : 2) << " " << n << " 1 " << n << "\n";
  int tag = 1;
  auto block = [&](int t, const std::vector<std::vector<int>>& els) {
    s << "2 1 " << t << " " << els.size() << "\n";
    for (const auto& e : els) {
      s << tag++;
      for (int v : e) s << " " << v;
      s << "\n";
    }
  };
  block(type, elements);
  if (!elements2.empty()) block(type2, elements2);
  s << "$EndElements\n";
  return s.str();
}

}  // namespace

TEST(GmshReader, ShippedMeshes) {
  struct Case {
    const char* file;
    int dim;
    CellType type;
    std::vector<std::string> boundaries;
  };
  const Case cases[] = {
      {"square.geo", 2, CellType::tri3, {"left", "right", "bottom", "top"}},
      {"square_quad.geo", 2, CellType::quad4, {"left", "right", "bottom", "top"}},
      {"lshape.geo", 2, CellType::tri3, {"left", "bottom", "other"}},
      {"cube.geo", 3, CellType::tet4, {"left", "right", "front", "back", "bottom", "top"}},
      {"cube_hex.geo", 3, CellType::hex8, {"left", "right", "front", "back", "bottom", "top"}},
      {"eighth_sphere.geo", 3, CellType::tet4, {"curved", "x0", "y0", "z0"}},
      {"quarter_sphere.geo", 3, CellType::tet4, {"curved", "x0", "y0", "z0"}},
      {"hemisphere.geo", 3, CellType::tet4, {"curved", "flat"}},
      {"halfdisc.geo", 2, CellType::tri3, {"curved", "flat"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    LoadedMesh lm = load_mesh(data(c.file));
    const Mesh& m = lm.mesh;
    EXPECT_EQ(m.dim, c.dim);
    EXPECT_EQ(m.cell_type, c.type);
    EXPECT_GT(m.n_cells(), 0);
    EXPECT_TRUE(lm.projector);
    EXPECT_EQ(m.material_names.count("body"), 1u);
    EXPECT_EQ(m.boundary_names.size(), c.boundaries.size());
    for (const auto& b : c.boundaries) EXPECT_EQ(m.boundary_names.count(b), 1u) << b;
    EXPECT_EQ(m.facet_entity.size(), size_t(m.n_facets()));
    for (const auto& e : m.facet_entity) EXPECT_EQ(e.dim, c.dim - 1);
    // Every node is used by a cell (compact numbering).
    std::vector<char> used(m.n_nodes(), 0);
    for (int v : m.cells) used[v] = 1;
    EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
    EXPECT_NO_THROW(validate_mesh(m));
    EXPECT_NO_THROW(match_facets_to_cells(m));
  }
}

TEST(GmshReader, CubeIsStructuredAndFacetsPointOutward) {
  LoadedMesh lm = load_mesh(data("cube.geo"), {.parameters = {{"N", 2}}});
  const Mesh& m = lm.mesh;
  EXPECT_EQ(m.n_cells(), 6 * 8);
  EXPECT_EQ(m.n_nodes(), 27);
  EXPECT_EQ(m.n_facets(), 6 * 4 * 2);
  // The outward normal of each named face is known.
  const std::map<std::string, Point> normal = {{"left", {-1, 0, 0}}, {"right", {1, 0, 0}},   {"front", {0, -1, 0}},
                                               {"back", {0, 1, 0}},  {"bottom", {0, 0, -1}}, {"top", {0, 0, 1}}};
  for (int f = 0; f < m.n_facets(); ++f) {
    const Point &a = m.nodes[m.facet_node(f, 0)], &b = m.nodes[m.facet_node(f, 1)], &c = m.nodes[m.facet_node(f, 2)];
    const Point u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const Point n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    std::string name;
    for (const auto& [k, t] : m.boundary_names)
      if (t == m.facet_tag[f]) name = k;
    const Point& e = normal.at(name);
    EXPECT_GT(n[0] * e[0] + n[1] * e[1] + n[2] * e[2], 0.0) << name;
  }
  // Default N = 4 again: ONELAB parameters of earlier loads must not persist.
  EXPECT_EQ(load_mesh(data("cube.geo")).mesh.n_cells(), 6 * 64);
}

// gmsh ignores a value for a constant the file does not declare: a typo
// would leave the default mesh in place, so the reader refuses it.
TEST(GmshReader, ParametersMustBeDeclaredAndSizesFinite) {
  EXPECT_EQ(load_mesh(data("cube.geo"), {.parameters = {{"N", 1}}}).mesh.n_cells(), 6);
  try {
    load_mesh(data("cube.geo"), {.parameters = {{"n", 2}}});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'n' is not a DefineConstant of this file (it has: N)"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(load_mesh(data("cube.geo"), {.parameters = {{"N", std::nan("")}}}), std::runtime_error);
  EXPECT_THROW(load_mesh(data("cube.geo"), {.mesh_size = std::numeric_limits<double>::infinity()}), std::runtime_error);
}

TEST(GmshReader, MeshSizeOption) {
  const int coarse = load_mesh(data("square.geo")).mesh.n_cells();
  const int fine = load_mesh(data("square.geo"), {.mesh_size = 0.05}).mesh.n_cells();
  EXPECT_GT(fine, 10 * coarse);
  // And the option does not leak into the next load.
  EXPECT_EQ(load_mesh(data("square.geo")).mesh.n_cells(), coarse);
}

TEST(GmshReader, MshRoundTrip) {
  const std::string msh = scratch("square_roundtrip.msh");
  convert_to_msh(data("square.geo"), msh);
  LoadedMesh a = load_mesh(data("square.geo"));
  LoadedMesh b = load_mesh(msh);
  EXPECT_FALSE(b.projector);  // discrete entities only
  EXPECT_EQ(a.mesh.n_nodes(), b.mesh.n_nodes());
  EXPECT_EQ(a.mesh.n_cells(), b.mesh.n_cells());
  EXPECT_EQ(a.mesh.n_facets(), b.mesh.n_facets());
  EXPECT_EQ(a.mesh.boundary_names, b.mesh.boundary_names);
  EXPECT_EQ(a.mesh.material_names, b.mesh.material_names);
  EXPECT_EQ(a.mesh.cell_material, b.mesh.cell_material);
}

TEST(GmshReader, ProjectorSurvivesLaterLoads) {
  LoadedMesh sq = load_mesh(data("square.geo"));
  LoadedMesh sq2 = load_mesh(data("square.geo"));  // same file: shares the CAD
  LoadedMesh cube = load_mesh(data("cube.geo"), {.parameters = {{"N", 1}}});
  const int bottom = sq.mesh.boundary_names.at("bottom");
  GeometricEntity e;
  for (int f = 0; f < sq.mesh.n_facets(); ++f)
    if (sq.mesh.facet_tag[f] == bottom) e = sq.mesh.facet_entity[f];
  ASSERT_EQ(e.dim, 1);
  std::vector<Point> p = {{0.3, 0.2, 0.0}, {0.7, -0.1, 0.0}};
  sq.projector->project(e, p);
  EXPECT_NEAR(p[0][0], 0.3, 1e-14);
  EXPECT_NEAR(p[0][1], 0.0, 1e-14);
  EXPECT_NEAR(p[1][1], 0.0, 1e-14);
  std::vector<Point> q = {{0.5, 0.5, 0.0}};
  sq2.projector->project(e, q);
  EXPECT_NEAR(q[0][1], 0.0, 1e-14);
  // Two faces of the cube share exactly one edge.
  const auto& cm = cube.mesh;
  GeometricEntity left, bottom3;
  for (int f = 0; f < cm.n_facets(); ++f) {
    if (cm.facet_tag[f] == cm.boundary_names.at("left")) left = cm.facet_entity[f];
    if (cm.facet_tag[f] == cm.boundary_names.at("bottom")) bottom3 = cm.facet_entity[f];
  }
  const GeometricEntity edge = cube.projector->common_boundary(left, bottom3, {0.0, 0.5, 0.0});
  ASSERT_EQ(edge.dim, 1);
  std::vector<Point> r = {{0.1, 0.4, 0.2}};
  cube.projector->project(edge, r);
  EXPECT_NEAR(r[0][0], 0.0, 1e-14);
  EXPECT_NEAR(r[0][1], 0.4, 1e-14);
  EXPECT_NEAR(r[0][2], 0.0, 1e-14);
  GeometricEntity top;
  for (int f = 0; f < cm.n_facets(); ++f)
    if (cm.facet_tag[f] == cm.boundary_names.at("top")) top = cm.facet_entity[f];
  EXPECT_EQ(cube.projector->common_boundary(top, bottom3, {0, 0, 0}).dim, -1);
}

// Every load has a gmsh model of its own: a later load of another file with
// the same base name, or of the same file with other parameters, leaves the
// earlier projectors valid (they used to be invalidated by gmsh's naming of
// models after the file).
TEST(GmshReader, SameBaseNameKeepsBothModels) {
  const std::string copy = scratch("square.geo");
  std::filesystem::copy_file(data("square.geo"), copy, std::filesystem::copy_options::overwrite_existing);
  LoadedMesh a = load_mesh(data("square.geo"));
  LoadedMesh b = load_mesh(copy);  // another file named square.geo
  std::vector<Point> p = {{0.5, 0.5, 0.0}}, q = p;
  EXPECT_NO_THROW(b.projector->project({1, 1}, p));
  EXPECT_NO_THROW(a.projector->project({1, 1}, q));
  EXPECT_EQ(p, q);
}

TEST(GmshReader, SameFileWithOtherParametersKeepsBothModels) {
  // hertz_halfdisc.geo's arc {Circle 1, 2}: only the mesh size differs, so
  // check the parameters did reach the second load (more cells) and that
  // both projectors still project onto the unit circle around (0, 1).
  LoadedMesh coarse = load_mesh(data("hertz_halfdisc.geo"), {.parameters = {{"hc", 0.2}, {"h", 0.4}}});
  LoadedMesh fine = load_mesh(data("hertz_halfdisc.geo"), {.parameters = {{"hc", 0.05}, {"h", 0.2}}});
  LoadedMesh coarse_again = load_mesh(data("hertz_halfdisc.geo"), {.parameters = {{"hc", 0.2}, {"h", 0.4}}});
  EXPECT_LT(coarse.mesh.n_cells(), fine.mesh.n_cells());
  EXPECT_EQ(coarse.mesh.n_cells(), coarse_again.mesh.n_cells());  // parser state does not leak
  for (const LoadedMesh* m : {&coarse, &fine, &coarse_again}) {
    std::vector<Point> p = {{0.5, 0.2, 0.0}};
    m->projector->project({1, 2}, p);
    EXPECT_NEAR(std::hypot(p[0][0], p[0][1] - 1.0), 1.0, 1e-12);
  }
}

// The section structure of ASCII .msh files is checked before gmsh parses
// them (a stray byte in a header corrupts gmsh 4.8's heap): each defect is
// named with its line.
TEST(GmshReader, MshSectionStructure) {
  const std::string good = msh_2d(2, {{1, 2, 3}, {1, 3, 4}});
  const std::string file = scratch("sections.msh");
  write_file(file, good);
  EXPECT_EQ(load_mesh(file).mesh.n_cells(), 2);
  // A comment section may hold anything, even lines starting with '$'.
  write_file(file, good + "$Comments\n$not a tag\nfree text\n$EndComments\n");
  EXPECT_EQ(load_mesh(file).mesh.n_cells(), 2);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  write_file(file, replaced("$Nodes\n1 5 1 5", "$Nodes\n1 5 x 5"));
  expect_load_error(file, "line 9: the $Nodes header line must hold 4 non-negative integers, not '1 5 x 5'");
  write_file(file, replaced("$Elements\n", "$Elements 7\n"));
  expect_load_error(file, "malformed section tag '$Elements 7'");
  write_file(file, replaced("$EndNodes\n", ""));
  expect_load_error(file, "'$Elements' inside the $Nodes section of line 8 (expected $EndNodes first)");
  write_file(file, good.substr(0, good.find("$EndElements")));
  expect_load_error(file, "the $Elements section of line 22 has no $EndElements");
  write_file(file, replaced("$MeshFormat\n4.1 0 8", "$MeshFormat\nfour 0 8"));
  expect_load_error(file, "line 2: expected '<version> <0|1> <data size>' in $MeshFormat");
  write_file(file, "$Nodes\n");
  expect_load_error(file, "line 1: a .msh file starts with $MeshFormat");
}

TEST(GmshReader, Errors) {
  expect_load_error(data("does_not_exist.geo"), "does not exist");
  expect_load_error(data("bad/syntax_error.geo"), "syntax error");
  expect_load_error(data("bad/inverted.msh"), "element 2 is inverted");
  // A file on which gmsh 4.8's own parser corrupts its heap (found by fuzzing, fuzz/third_party/): refused by
  // the section check before gmsh sees it, with the line, the process lives on.
  expect_load_error(data("bad/gmsh_crash_nodes_header.msh"), "line 8: malformed section tag '$Nodes\\xef");
  // gmsh still works after an error.
  EXPECT_EQ(load_mesh(data("square_quad.geo")).mesh.n_cells(), 16);

  const std::string mixed = scratch("mixed.msh");
  write_file(mixed, msh_2d(3, {{1, 2, 3, 4}}, 2, {{2, 5, 3}}));
  expect_load_error(mixed, "mixed element types");

  const std::string second = scratch("second_order.geo");
  write_file(second,
             "SetFactory(\"OpenCASCADE\");\nRectangle(1) = {0, 0, 0, 1, 1};\n"
             "Mesh.ElementOrder = 2;\nMesh.MeshSizeMax = 0.5;\n");
  expect_load_error(second, "unsupported element type");

  const std::string lines = scratch("only_lines.geo");
  write_file(lines, "Point(1) = {0, 0, 0, 0.5};\nPoint(2) = {1, 0, 0, 0.5};\nLine(1) = {1, 2};\n");
  expect_load_error(lines, "only 1D elements");

  const std::string mixed_orientation = scratch("mixed_orientation.msh");
  write_file(mixed_orientation, msh_2d(2, {{1, 2, 3}, {1, 4, 3}}));
  expect_load_error(mixed_orientation, "mixed orientation");

  const std::string degenerate = scratch("degenerate.msh");
  write_file(degenerate, msh_2d(2, {{1, 2, 3}, {1, 2, 5}}));
  expect_load_error(degenerate, "degenerate");
}

namespace {

// A .msh 4.1 file of triangles on the given nodes (tag, x, y): one surface
// entity, node and element tags as given (not 1..n).
std::string msh_triangles(const std::vector<std::tuple<int, std::string, std::string>>& nodes,
                          const std::vector<std::pair<int, std::array<int, 3>>>& triangles) {
  std::ostringstream s;
  s << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n1 -10 -10 0 10 10 0 0 0\n$EndEntities\n";
  int lo = 1 << 30, hi = 0;
  for (const auto& [t, x, y] : nodes) lo = std::min(lo, t), hi = std::max(hi, t);
  s << "$Nodes\n1 " << nodes.size() << " " << lo << " " << hi << "\n2 1 0 " << nodes.size() << "\n";
  for (const auto& n : nodes) s << std::get<0>(n) << "\n";
  for (const auto& [t, x, y] : nodes) s << x << " " << y << " 0\n";
  lo = 1 << 30, hi = 0;
  for (const auto& [t, v] : triangles) lo = std::min(lo, t), hi = std::max(hi, t);
  s << "$EndNodes\n$Elements\n1 " << triangles.size() << " " << lo << " " << hi << "\n2 1 2 " << triangles.size()
    << "\n";
  for (const auto& [t, v] : triangles) s << t << " " << v[0] << " " << v[1] << " " << v[2] << "\n";
  s << "$EndElements\n";
  return s.str();
}

}  // namespace

// Errors name the file's tags, not internal 0-based indices: the second
// triangle (element tag 102, node tags 11..15) is inverted.
TEST(GmshReader, ErrorsNameTheFilesElementAndNodeTags) {
  const std::string file = scratch("tagged_inverted.msh");
  write_file(file, msh_triangles({{11, "0", "0"}, {12, "1", "0"}, {13, "1", "1"}, {14, "0", "1"}, {15, "2", "0"}},
                                 {{101, {11, 12, 13}}, {102, {12, 13, 15}}}));
  expect_load_error(file, "element 102 is inverted");
  expect_load_error(file, "node 15 (2, 0, 0)");
}

// NaN or infinite coordinates are their own error, naming the node's tag
// (they used to be reported as an "inverted" cell).
TEST(GmshReader, NonFiniteCoordinatesNameTheNode) {
  for (const char* bad : {"nan", "inf", "-inf"}) {
    const std::string file = scratch(std::string("non_finite_") + (bad[0] == '-' ? "minf" : bad) + ".msh");
    write_file(file, msh_triangles({{21, "0", "0"}, {22, "1", "0"}, {23, bad, "1"}, {24, "0", "1"}},
                                   {{7, {21, 22, 23}}, {8, {21, 23, 24}}}));
    try {
      load_mesh(file);
      ADD_FAILURE() << "no exception for " << bad;
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(file), std::string::npos) << msg;
      EXPECT_NE(msg.find("node 23 has a non-finite coordinate"), std::string::npos) << msg;
      EXPECT_EQ(msg.find("inverted"), std::string::npos) << msg;
    }
  }
}

// [0,2]x[0,1] in four triangles; the cells right of x = 1 use a copy (tag
// 7) of the node (1,0) (tag 2): the body stays connected through (1,1), but
// the edge x = 1, 0 < y < 1 is cut open. Refused, naming both tags and the
// point.
TEST(GmshReader, CoincidentNodesInsideOneBodyAreASlit) {
  const std::string file = scratch("slit.msh");
  write_file(
      file,
      msh_triangles(
          {{1, "0", "0"}, {2, "1", "0"}, {3, "2", "0"}, {4, "0", "1"}, {5, "1", "1"}, {6, "2", "1"}, {7, "1", "0"}},
          {{1, {1, 2, 5}}, {2, {1, 5, 4}}, {3, {7, 3, 6}}, {4, {7, 6, 5}}}));
  expect_load_error(file, "node 2 and node 7 coincide at (1, 0, 0)");
  expect_load_error(file, "slit");
  // Up to a tolerance relative to the mesh size.
  const std::string near = scratch("slit_near.msh");
  write_file(near, msh_triangles({{1, "0", "0"},
                                  {2, "1", "0"},
                                  {3, "2", "0"},
                                  {4, "0", "1"},
                                  {5, "1", "1"},
                                  {6, "2", "1"},
                                  {7, "1.000000000001", "0"}},
                                 {{1, {1, 2, 5}}, {2, {1, 5, 4}}, {3, {7, 3, 6}}, {4, {7, 6, 5}}}));
  expect_load_error(near, "node 2 and node 7 coincide");
}

// Two bodies touching along x = 1 with their own nodes (the two sides of a
// mortar interface): accepted, they are two connected components.
TEST(GmshReader, CoincidentNodesOfTwoBodiesAreAccepted) {
  const std::string file = scratch("two_touching_bodies.msh");
  write_file(file, msh_triangles({{1, "0", "0"},
                                  {2, "1", "0"},
                                  {3, "2", "0"},
                                  {4, "0", "1"},
                                  {5, "1", "1"},
                                  {6, "2", "1"},
                                  {7, "1", "0"},
                                  {8, "1", "1"}},
                                 {{1, {1, 2, 5}}, {2, {1, 5, 4}}, {3, {7, 3, 6}}, {4, {7, 6, 8}}}));
  const LoadedMesh lm = load_mesh(file);
  EXPECT_EQ(lm.mesh.n_nodes(), 8);
  EXPECT_EQ(find_coincident_nodes(lm.mesh, coincidence_tolerance(lm.mesh)).size(), 2u);
  EXPECT_EQ(lm.mesh.node_file_tag, std::vector<std::size_t>({1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(lm.mesh.cell_file_tag, std::vector<std::size_t>({1, 2, 3, 4}));
}

// The search is a sort, not a double loop: 250,000 nodes on a lattice (none
// coincident) plus one copy take well under a second.
TEST(GmshReader, CoincidentNodeSearchIsFast) {
  Mesh m;
  m.dim = 2;
  const int n = 500;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.nodes.push_back({i * 1e-3, j * 1e-3, 0.0});
  m.nodes.push_back(m.nodes[123456]);
  const auto pairs = find_coincident_nodes(m, 1e-9);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], std::make_pair(123456, n * n));
}

TEST(GmshReader, ClockwiseMeshIsFlipped) {
  const std::string cw = scratch("clockwise.msh");
  write_file(cw, msh_2d(2, {{1, 3, 2}, {1, 4, 3}}));
  LoadedMesh lm = load_mesh(cw);
  EXPECT_FALSE(lm.projector);
  EXPECT_EQ(lm.mesh.n_cells(), 2);
  EXPECT_EQ(lm.mesh.n_nodes(), 4);  // node 5 is unused and dropped
  EXPECT_EQ(lm.mesh.cell_material, std::vector<int>({0, 0}));
  EXPECT_NEAR(cell_volume(lm.mesh, 0) + cell_volume(lm.mesh, 1), 1.0, 1e-15);
  EXPECT_GT(cell_volume(lm.mesh, 0), 0.0);

  const std::string cwq = scratch("clockwise_quad.msh");
  write_file(cwq, msh_2d(3, {{1, 4, 3, 2}}));
  EXPECT_NEAR(cell_volume(load_mesh(cwq).mesh, 0), 1.0, 1e-15);
}
