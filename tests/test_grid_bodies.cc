// Tests of grid/bodies: merging meshes of separate files into one disjoint
// mesh (sizes, renumbered ids, the naming rule, rejected inputs), the
// projector dispatching to each body's own gmsh model (also for one .geo
// loaded twice with different parameters), refinement keeping the bodies,
// and the connected bodies of a single multi-volume file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "grid/bodies.hh"
#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"

using namespace cmg::grid;

namespace {

std::string data(const std::string& f) { return std::string(CONTACTMG_DATA_DIR) + "/" + f; }

Body body(const std::string& name, const std::string& file, const MeshReadOptions& o = {}) {
  LoadedMesh m = load_mesh(data(file), o);
  return {name, std::move(m.mesh), std::move(m.projector)};
}

// The two half discs of data/hertz_two_cylinders.geo from one file.
LoadedMesh two_discs() {
  std::vector<Body> b;
  b.push_back(body("upper", "hertz_disc_body.geo", {.parameters = {{"side", 1}}}));
  b.push_back(body("lower", "hertz_disc_body.geo", {.parameters = {{"side", -1}, {"ratio", 2.5}}}));
  return merge_bodies(std::move(b));
}

}  // namespace

TEST(Bodies, MergedSizesIdsAndNames) {
  const Mesh a = load_mesh(data("square.geo")).mesh;
  const Mesh b = load_mesh(data("lshape.geo")).mesh;
  std::vector<Body> bodies;
  bodies.push_back(body("a", "square.geo"));
  bodies.push_back(body("b", "lshape.geo"));
  const Mesh m = merge_bodies(std::move(bodies)).mesh;
  EXPECT_EQ(m.n_nodes(), a.n_nodes() + b.n_nodes());
  EXPECT_EQ(m.n_cells(), a.n_cells() + b.n_cells());
  EXPECT_EQ(m.n_facets(), a.n_facets() + b.n_facets());
  ASSERT_EQ(m.n_bodies(), 2);
  EXPECT_EQ(m.bodies[1].name, "b");
  EXPECT_EQ(m.bodies[1].source, data("lshape.geo"));
  EXPECT_NE(m.source.find("lshape.geo"), std::string::npos);
  // Body 1's nodes and cells follow body 0's, shifted.
  EXPECT_EQ(m.nodes[a.n_nodes()], b.nodes[0]);
  EXPECT_EQ(m.cell_node(a.n_cells(), 0), b.cell_node(0, 0) + a.n_nodes());
  EXPECT_EQ(m.node_body[a.n_nodes() - 1], 0);
  EXPECT_EQ(m.node_body[a.n_nodes()], 1);
  EXPECT_EQ(m.cell_body.back(), 1);
  // Every name qualified; unqualified only where unique.
  for (const auto& [n, id] : a.boundary_names) EXPECT_TRUE(m.boundary_names.count("a/" + n)) << n;
  for (const auto& [n, id] : b.boundary_names) EXPECT_TRUE(m.boundary_names.count("b/" + n)) << n;
  for (const auto& [n, id] : m.boundary_names) {
    if (n.find('/') != std::string::npos) continue;
    EXPECT_NE(a.boundary_names.count(n), b.boundary_names.count(n)) << n << " is in both bodies";
  }
  EXPECT_FALSE(m.material_names.count("body"));  // both files call their surface "body"
  EXPECT_NE(m.material_names.at("a/body"), m.material_names.at("b/body"));
  // Distinct ids per body, even where the files used the same ones.
  std::vector<int> tags_a, tags_b;
  for (int f = 0; f < m.n_facets(); ++f) (f < a.n_facets() ? tags_a : tags_b).push_back(m.facet_tag[f]);
  for (int t : tags_a) EXPECT_EQ(std::count(tags_b.begin(), tags_b.end(), t), 0);
  EXPECT_EQ(m.boundary_names.at("a/bottom"),
            m.facet_tag[std::find(a.facet_tag.begin(), a.facet_tag.end(), a.boundary_names.at("bottom")) -
                        a.facet_tag.begin()]);
}

TEST(Bodies, FindNameQualifiedUniqueAndAmbiguous) {
  const LoadedMesh m = two_discs();
  const auto& names = m.mesh.boundary_names;
  EXPECT_GE(find_name(names, "upper/contact").id, 1);
  EXPECT_NE(find_name(names, "upper/contact").id, find_name(names, "lower/contact").id);
  const NameMatch amb = find_name(names, "contact");
  EXPECT_TRUE(amb.ambiguous());
  EXPECT_EQ(amb.candidates, (std::vector<std::string>{"lower/contact", "upper/contact"}));
  const NameMatch none = find_name(names, "nothing");
  EXPECT_EQ(none.id, -1);
  EXPECT_FALSE(none.ambiguous());
  EXPECT_TRUE(find_name(names, "upper/nothing").candidates.empty());
}

TEST(Bodies, RejectedInputs) {
  auto expect_error = [](std::vector<Body> b, const std::vector<std::string>& words) {
    try {
      merge_bodies(std::move(b));
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      for (const auto& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
    }
  };
  {
    std::vector<Body> b;
    b.push_back(body("tri", "square.geo"));
    b.push_back(body("quad", "square_quad.geo"));
    expect_error(std::move(b), {"same cell type", "square.geo", "square_quad.geo", "tri3", "quad4"});
  }
  {
    std::vector<Body> b;
    b.push_back(body("s", "square.geo"));
    b.push_back(body("s", "square.geo"));
    expect_error(std::move(b), {"two bodies named 's'"});
  }
  {
    std::vector<Body> b;
    b.push_back(body("a/b", "square.geo"));
    expect_error(std::move(b), {"'a/b'"});
  }
  expect_error({}, {"no bodies"});
}

// One .geo twice with different parameters: each body keeps its own gmsh
// model, and the merged projector sends an entity to the right one.
TEST(Bodies, ProjectorDispatchesToEachBodysModel) {
  const LoadedMesh m = two_discs();
  ASSERT_TRUE(m.projector);
  const Mesh& mesh = m.mesh;
  GeometricEntity arc_upper, arc_lower;
  for (int f = 0; f < mesh.n_facets(); ++f) {
    const int body = mesh.node_body[mesh.facet_node(f, 0)];
    if (mesh.facet_tag[f] == mesh.boundary_names.at("upper/contact")) arc_upper = mesh.facet_entity[f];
    if (mesh.facet_tag[f] == mesh.boundary_names.at("lower/contact")) arc_lower = mesh.facet_entity[f];
    if (mesh.facet_entity[f].dim >= 0) EXPECT_EQ(mesh.facet_entity[f].tag / kBodyTagStride, body);
  }
  ASSERT_EQ(arc_upper.dim, 1);
  ASSERT_EQ(arc_lower.dim, 1);
  EXPECT_EQ(arc_upper.tag % kBodyTagStride, arc_lower.tag % kBodyTagStride);  // same tags in both files
  std::vector<Point> p = {{0.1, 0.5, 0.0}}, q = p;
  m.projector->project(arc_upper, p);  // onto the circle around (0, 1)
  m.projector->project(arc_lower, q);  // onto the circle around (0, -1)
  EXPECT_NEAR(std::hypot(p[0][0], p[0][1] - 1.0), 1.0, 1e-10);
  EXPECT_NEAR(std::hypot(q[0][0], q[0][1] + 1.0), 1.0, 1e-10);
  EXPECT_EQ(m.projector->common_boundary(arc_upper, arc_lower, {0, 0, 0}).dim, -1);
}

// Refining the merged mesh refines each body on its own: sizes add up, the
// bodies are kept, and the curved boundaries stay on their circles.
TEST(Bodies, HierarchyOfMergedMeshIsOnePerBody) {
  LoadedMesh m = two_discs();
  const GridHierarchy merged(m.mesh, 2, m.projector.get());
  int nodes = 0, cells = 0;
  for (const auto& [params, name] : std::vector<std::pair<std::map<std::string, double>, std::string>>{
           {{{"side", 1}}, "upper"}, {{{"side", -1}, {"ratio", 2.5}}, "lower"}}) {
    LoadedMesh one = load_mesh(data("hertz_disc_body.geo"), {.parameters = params});
    const GridHierarchy h(one.mesh, 2, one.projector.get());
    nodes += h.finest().n_nodes();
    cells += h.finest().n_cells();
  }
  const Mesh& fine = merged.finest();
  EXPECT_EQ(fine.n_nodes(), nodes);
  EXPECT_EQ(fine.n_cells(), cells);
  ASSERT_EQ(fine.n_bodies(), 2);
  ASSERT_EQ(int(fine.node_body.size()), fine.n_nodes());
  ASSERT_EQ(int(fine.cell_body.size()), fine.n_cells());
  double worst = 0;
  for (int f = 0; f < fine.n_facets(); ++f) {
    const bool upper = fine.facet_tag[f] == fine.boundary_names.at("upper/contact");
    const bool lower = fine.facet_tag[f] == fine.boundary_names.at("lower/contact");
    if (!upper && !lower) continue;
    for (int k = 0; k < 2; ++k) {
      const int v = fine.facet_node(f, k);
      EXPECT_EQ(fine.node_body[v], upper ? 0 : 1);
      const Point& p = fine.nodes[v];
      worst = std::max(worst, std::fabs(std::hypot(p[0], p[1] - (upper ? 1.0 : -1.0)) - 1.0));
    }
  }
  EXPECT_LT(worst, 1e-10);
  const BodyPart lower = body_part(fine, 1);
  EXPECT_EQ(int(lower.cells.size()) + int(body_part(fine, 0).cells.size()), fine.n_cells());
}

TEST(Bodies, ConnectedBodiesOfOneFile) {
  Mesh m = load_mesh(data("hertz_two_cylinders.geo")).mesh;
  const std::map<std::string, int> names = m.boundary_names;
  label_connected_bodies(m);
  ASSERT_EQ(m.n_bodies(), 2);
  EXPECT_EQ(m.bodies[0].name == "upper" ? m.bodies[1].name : m.bodies[0].name, "lower");
  EXPECT_EQ(m.boundary_names, names);  // names are not touched
  for (int c = 0; c < m.n_cells(); ++c)
    EXPECT_EQ(m.bodies[m.cell_body[c]].name, m.cell_material[c] == m.material_names.at("upper") ? "upper" : "lower");
  Mesh square = load_mesh(data("square.geo")).mesh;
  label_connected_bodies(square);
  EXPECT_EQ(square.n_bodies(), 1);
  EXPECT_TRUE(square.cell_body.empty());
}

// The point of the file-per-body layout of data/hertz_two_cylinders_files.toml:
// the same mesh as the two-surface file, up to the numbering.
TEST(Bodies, SeparateFilesMeshLikeOneFile) {
  const Mesh one = load_mesh(data("hertz_two_cylinders.geo")).mesh;
  const Mesh two = two_discs().mesh;
  ASSERT_EQ(one.n_nodes(), two.n_nodes());
  ASSERT_EQ(one.n_cells(), two.n_cells());
  auto a = one.nodes, b = two.nodes;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
}
