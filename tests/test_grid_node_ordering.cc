// Tests of grid/node_ordering and of the hierarchy's breadth-first levels:
// the numbering is a permutation that brings neighbours close (the mean
// index distance along the cells' edges falls by an order of magnitude on a
// refined cube), a renumbered mesh is the same mesh (every cell and facet
// keeps its points, bodies follow), components and nodes in no cell are
// numbered in order, bad permutations are refused, and a hierarchy in
// either numbering has the same levels and prolongations up to the
// permutation, with every refined level's search starting where the level
// below started.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"
#include "grid/mesh_geometry.hh"
#include "grid/node_ordering.hh"

using namespace cmg::grid;

namespace {

std::string data(const std::string& f) { return std::string(CONTACTMG_DATA_DIR) + "/" + f; }

/// Mean |v − w| over all pairs of nodes of one cell: how far apart a
/// sparse kernel's row and the columns it gathers lie.
double mean_distance(const Mesh& m) {
  const int npc = nodes_per_cell(m.cell_type);
  double sum = 0.0, count = 0.0;
  for (int c = 0; c < m.n_cells(); ++c)
    for (int a = 0; a < npc; ++a)
      for (int b = a + 1; b < npc; ++b) {
        sum += std::abs(m.cell_node(c, a) - m.cell_node(c, b));
        count += 1.0;
      }
  return sum / count;
}

bool is_permutation(const std::vector<int>& p) {
  std::vector<int> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < static_cast<int>(sorted.size()); ++k)
    if (sorted[k] != k) return false;
  return true;
}

/// Two unit squares of two triangles each, apart, and a node in no cell
/// between them: three components for the numbering.
Mesh two_squares() {
  Mesh m;
  m.dim = 2;
  m.cell_type = CellType::tri3;
  // Interleaved numbers, so that a numbering by components must reorder.
  m.nodes = {{0, 0, 0}, {5, 0, 0}, {1, 0, 0}, {6, 0, 0}, {3, 3, 0}, {1, 1, 0}, {6, 1, 0}, {0, 1, 0}, {5, 1, 0}};
  m.cells = {0, 2, 5, 0, 5, 7, 1, 3, 6, 1, 6, 8};
  m.cell_material = {1, 1, 1, 1};
  m.facets = {0, 2, 1, 3};
  m.facet_tag = {1, 1};
  m.node_body = {0, 1, 0, 1, 0, 0, 1, 0, 1};
  m.cell_body = {0, 0, 1, 1};
  m.bodies = {{"left", ""}, {"right", ""}};
  return m;
}

}  // namespace

TEST(NodeOrdering, BreadthFirstBringsNeighboursClose) {
  LoadedMesh lm = load_mesh(data("cube.geo"), {.parameters = {{"N", 2}}});
  const GridHierarchy h(lm.mesh, 4, nullptr, TetRefinement::shortest_diagonal, NodeOrdering::refinement);
  Mesh m = h.finest();
  const double before = mean_distance(m);
  const std::vector<int> number = breadth_first_numbering(m);
  ASSERT_TRUE(is_permutation(number));
  renumber_nodes(m, number);
  const double after = mean_distance(m);
  // Measured: 8,769 -> 439 on these 35,937 nodes (the refinement
  // numbering puts a coarse node and the midpoints around it far apart).
  EXPECT_LT(after, 0.1 * before) << before << " -> " << after;
  EXPECT_LT(after, 0.02 * m.n_nodes());
}

TEST(NodeOrdering, ARenumberedMeshIsTheSameMesh) {
  LoadedMesh lm = load_mesh(data("cube.geo"), {.parameters = {{"N", 2}}});
  const GridHierarchy h(lm.mesh, 1, nullptr, TetRefinement::shortest_diagonal, NodeOrdering::refinement);
  const Mesh& old = h.finest();
  Mesh m = old;
  renumber_nodes(m, breadth_first_numbering(m));
  EXPECT_NO_THROW(validate_mesh(m));
  for (int c = 0; c < m.n_cells(); ++c)
    for (int k = 0; k < nodes_per_cell(m.cell_type); ++k)
      ASSERT_EQ(m.nodes[m.cell_node(c, k)], old.nodes[old.cell_node(c, k)]) << "cell " << c;
  for (int f = 0; f < m.n_facets(); ++f)
    for (int k = 0; k < nodes_per_facet(facet_type(m.cell_type)); ++k)
      ASSERT_EQ(m.nodes[m.facet_node(f, k)], old.nodes[old.facet_node(f, k)]) << "facet " << f;
  double v_new = 0.0, v_old = 0.0;
  for (int c = 0; c < m.n_cells(); ++c) {
    v_new += cell_volume(m, c);
    v_old += cell_volume(old, c);
  }
  EXPECT_NEAR(v_new, v_old, 1e-12);
}

TEST(NodeOrdering, ComponentsComeOneAfterAnotherAndLooseNodesLast) {
  Mesh m = two_squares();
  const Mesh old = m;
  const std::vector<int> number = breadth_first_numbering(m, false);
  ASSERT_TRUE(is_permutation(number));
  // The left square (old nodes 0, 2, 5, 7) first, from its lowest node;
  // then the right one (1, 3, 6, 8); the loose node 4 last.
  EXPECT_EQ(number[0], 0);
  for (int v : {2, 5, 7}) EXPECT_LT(number[v], 4) << v;
  for (int v : {1, 3, 6, 8}) EXPECT_TRUE(number[v] >= 4 && number[v] < 8) << v;
  EXPECT_EQ(number[1], 4);
  EXPECT_EQ(number[4], 8);
  renumber_nodes(m, number);
  for (int v = 0; v < old.n_nodes(); ++v) {
    EXPECT_EQ(m.nodes[number[v]], old.nodes[v]);
    EXPECT_EQ(m.node_body[number[v]], old.node_body[v]);
  }
  EXPECT_EQ(m.facet_node(1, 0), number[1]);
  // With a peripheral start the left square begins at a node other than 0,
  // still before the right square.
  const std::vector<int> peripheral = breadth_first_numbering(old, true);
  ASSERT_TRUE(is_permutation(peripheral));
  for (int v : {0, 2, 5, 7}) EXPECT_LT(peripheral[v], 4) << v;
  EXPECT_EQ(peripheral[4], 8);
}

TEST(NodeOrdering, NotAPermutationIsRefused) {
  Mesh m = two_squares();
  EXPECT_THROW(renumber_nodes(m, {0, 1, 2}), std::invalid_argument);
  EXPECT_THROW(renumber_nodes(m, {0, 1, 2, 3, 4, 5, 6, 7, 7}), std::invalid_argument);
  EXPECT_THROW(renumber_nodes(m, {0, 1, 2, 3, 4, 5, 6, 7, 9}), std::invalid_argument);
  EXPECT_EQ(m.cells, two_squares().cells);  // unchanged
}

TEST(NodeOrdering, HierarchiesInEitherNumberingAreTheSame) {
  for (const char* file : {"square.geo", "cube.geo", "cube_hex.geo"}) {
    SCOPED_TRACE(file);
    std::map<std::string, double> p;
    if (std::string(file).rfind("cube", 0) == 0) p = {{"N", 2}};
    LoadedMesh lm = load_mesh(data(file), {.parameters = p});
    const GridHierarchy a(lm.mesh, 3, lm.projector.get(), TetRefinement::shortest_diagonal, NodeOrdering::refinement);
    const GridHierarchy b(lm.mesh, 3, lm.projector.get());  // breadth-first, the default
    Eigen::VectorXd ua = Eigen::VectorXd::LinSpaced(a.level(0).n_nodes(), 0.0, 1.0).array().sin();
    Eigen::VectorXd ub = ua;
    for (int l = 1; l < a.n_levels(); ++l) {
      const Mesh &ma = a.level(l), &mb = b.level(l);
      ASSERT_EQ(ma.cells.size(), mb.cells.size());
      // The same points (found by their coordinates: both refine alike) and
      // the same cells, in another order (order_cells_by_nodes).
      std::map<Point, int> node_of_b;
      for (int w = 0; w < mb.n_nodes(); ++w) node_of_b[mb.nodes[w]] = w;
      std::vector<int> b_of_a(ma.n_nodes(), -1);
      for (int v = 0; v < ma.n_nodes(); ++v) {
        const auto it = node_of_b.find(ma.nodes[v]);
        ASSERT_NE(it, node_of_b.end()) << "level " << l;
        b_of_a[v] = it->second;
      }
      ASSERT_TRUE(is_permutation(b_of_a));
      const int npc = nodes_per_cell(ma.cell_type);
      auto cell_set = [&](const Mesh& m, const std::vector<int>* map) {
        std::multiset<std::vector<int>> cells;
        for (int c = 0; c < m.n_cells(); ++c) {
          std::vector<int> v(m.cells.begin() + c * npc, m.cells.begin() + (c + 1) * npc);
          if (map)
            for (int& x : v) x = (*map)[x];
          std::sort(v.begin(), v.end());
          cells.insert(v);
        }
        return cells;
      };
      EXPECT_EQ(cell_set(ma, &b_of_a), cell_set(mb, nullptr)) << "level " << l;
      // The cells of the breadth-first levels in the order of their smallest node.
      for (int c = 1; c < mb.n_cells(); ++c) {
        const int prev = *std::min_element(mb.cells.begin() + (c - 1) * npc, mb.cells.begin() + c * npc);
        const int now = *std::min_element(mb.cells.begin() + c * npc, mb.cells.begin() + (c + 1) * npc);
        ASSERT_LE(prev, now) << "level " << l << " cell " << c;
      }
      // Measured on level 3: 504 -> 24 (square), 1,204 -> 116 (cube),
      // 1,723 -> 282 (hex cube).
      if (l == 3) {
        EXPECT_LT(mean_distance(mb), 0.25 * mean_distance(ma));
      }
      // The prolongations are one map: a non-linear coarse function
      // interpolated level by level lands on the same points.
      ua = a.prolongation(l) * ua;
      ub = b.prolongation(l) * ub;
      double diff = 0.0;
      for (int v = 0; v < ma.n_nodes(); ++v) diff = std::max(diff, std::abs(ua[v] - ub[b_of_a[v]]));
      EXPECT_LT(diff, 1e-14) << "level " << l;
      // Every search after the first starts at the node where the level
      // below started (its fronts follow the coarser ones).
      if (l >= 2) {
        EXPECT_EQ(mb.nodes[0], b.level(l - 1).nodes[0]) << "level " << l;
      }
    }
    EXPECT_EQ(a.level(0).nodes, b.level(0).nodes);  // the coarse mesh keeps its numbering
  }
}
