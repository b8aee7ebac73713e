// The distributed grid hierarchy against the serial one, on every rank
// count the test is started with: the same nodes (a bijection of the global
// numbers onto the serial nodes, by coordinates), the same cells, every cell
// owned once, and prolongations that reproduce linear functions through the
// global numbering (so copies carry the right numbers).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"
#include "mpi/parallel_test_support.hh"
#include "parallel/distributed_hierarchy.hh"
#include "parallel/distributed_system.hh"
#include "test_contact_meshes.hh"

namespace cmg::parallel {
namespace {

using contact::test::structured_mesh;

struct Case {
  grid::CellType type;
  int n, refinements;
};

class DistributedHierarchyTest : public ::testing::TestWithParam<Case> {};

TEST_P(DistributedHierarchyTest, SameNodesAndCellsAsTheSerialHierarchy) {
  const Case c = GetParam();
  const grid::Mesh coarse = structured_mesh(c.type, c.n);
  const grid::GridHierarchy serial(coarse, c.refinements, nullptr, grid::TetRefinement::shortest_diagonal,
                                   grid::NodeOrdering::refinement);
  const DistributedGridHierarchy h(MPI_COMM_WORLD, coarse, c.refinements);
  ASSERT_EQ(h.n_levels(), c.refinements + 1 - h.replicated_refinements());
  for (int l = 0; l < h.n_levels(); ++l) {
    const grid::Mesh& s = serial.level(l + h.replicated_refinements());
    const DistributedLevel& lev = h.level(l);
    EXPECT_EQ(lev.n_global_nodes, s.n_nodes()) << "level " << l;
    EXPECT_EQ(lev.n_global_cells, s.n_cells()) << "level " << l;
    for (int v = 0; v < lev.n_owned_nodes; ++v) ASSERT_EQ(lev.node_global[v], lev.first_node + v);
    for (int v = 0; v < lev.mesh.n_nodes(); ++v) {
      ASSERT_GE(lev.node_global[v], 0);
      ASSERT_LT(lev.node_global[v], lev.n_global_nodes);
    }
    // Rank 0 matches the gathered owned nodes with the serial ones.
    std::vector<double> none;
    std::vector<grid::Point> xyz;
    std::vector<double> ids(lev.n_owned_nodes);
    for (int v = 0; v < lev.n_owned_nodes; ++v) ids[v] = static_cast<double>(lev.node_global[v]);
    gather_nodal(h, l, ids, 1, none, xyz);
    if (h.rank() == 0) {
      ASSERT_EQ(static_cast<long>(xyz.size()), s.n_nodes());
      for (std::size_t i = 0; i < none.size(); ++i) ASSERT_EQ(none[i], static_cast<double>(i));
      const std::vector<int> match = test::match_nodes(xyz, s.nodes);
      std::vector<int> sorted = match;
      std::sort(sorted.begin(), sorted.end());
      for (int i = 0; i < static_cast<int>(sorted.size()); ++i) ASSERT_EQ(sorted[i], i) << "level " << l;
    }
  }
}

TEST_P(DistributedHierarchyTest, ProlongationsReproduceLinearFunctions) {
  const Case c = GetParam();
  const DistributedGridHierarchy h(MPI_COMM_WORLD, structured_mesh(c.type, c.n, 0.2), c.refinements);
  auto linear = [](const grid::Point& p) { return 1.0 + 2.0 * p[0] - 3.0 * p[1] + 0.5 * p[2]; };
  for (int l = 1; l < h.n_levels(); ++l) {
    const Handle<Mat> P = distributed_prolongation(h, l, 1);
    Handle<Vec> xc, xf;
    CMG_PETSC_CALL(MatCreateVecs(P, xc.out(), xf.out()));
    PetscScalar* a = nullptr;
    CMG_PETSC_CALL(VecGetArray(xc, &a));
    for (int v = 0; v < h.level(l - 1).n_owned_nodes; ++v) a[v] = linear(h.level(l - 1).mesh.nodes[v]);
    CMG_PETSC_CALL(VecRestoreArray(xc, &a));
    CMG_PETSC_CALL(MatMult(P, xc, xf));
    const std::vector<double> fine = owned_values(xf);
    for (int v = 0; v < h.level(l).n_owned_nodes; ++v)
      ASSERT_NEAR(fine[v], linear(h.level(l).mesh.nodes[v]), 1e-12) << "level " << l << " node " << v;
  }
}

/// A curved CAD boundary (new nodes projected by gmsh on every rank) and a
/// gmsh coarse mesh: every rank's cells, owned and ghost, are serial cells
/// (the same nodes at the same places), and every serial node is owned once.
TEST(DistributedHierarchy, CurvedBoundaryGivesTheSerialMeshOnEveryRank) {
  grid::MeshReadOptions ro;
  ro.mesh_size = 0.5;
  const grid::LoadedMesh loaded = grid::load_mesh(CONTACTMG_DATA_DIR "/hemisphere.geo", ro);
  const int refinements = 2;
  const grid::GridHierarchy serial(loaded.mesh, refinements, loaded.projector.get());
  const DistributedGridHierarchy h(MPI_COMM_WORLD, loaded.mesh, refinements, loaded.projector.get());
  const int npc = grid::nodes_per_cell(loaded.mesh.cell_type);
  for (int l = 0; l < h.n_levels(); ++l) {
    const grid::Mesh& s = serial.level(l + h.replicated_refinements());
    const DistributedLevel& lev = h.level(l);
    ASSERT_EQ(lev.n_global_nodes, s.n_nodes());
    const std::vector<int> at = test::match_nodes(lev.mesh.nodes, s.nodes);  // throws if a node is off
    std::set<std::vector<int>> serial_cells;
    for (int c = 0; c < s.n_cells(); ++c) {
      std::vector<int> key(s.cells.begin() + c * npc, s.cells.begin() + (c + 1) * npc);
      std::sort(key.begin(), key.end());
      serial_cells.insert(key);
    }
    int foreign = 0;
    for (int c = 0; c < lev.mesh.n_cells(); ++c) {
      std::vector<int> key;
      for (int k = 0; k < npc; ++k) key.push_back(at[lev.mesh.cell_node(c, k)]);
      std::sort(key.begin(), key.end());
      foreign += serial_cells.count(key) == 0;
    }
    EXPECT_EQ(foreign, 0) << "level " << l << ": cells that are not serial cells";
  }
}

TEST(DistributedHierarchy, RefinesACoarseMeshWithTooFewCellsBeforePartitioning) {
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  const grid::Mesh coarse = structured_mesh(grid::CellType::quad4, 1);  // one cell
  const DistributedGridHierarchy h(MPI_COMM_WORLD, coarse, 3, nullptr, grid::TetRefinement::shortest_diagonal, 4);
  const int expected = ranks == 1 ? 1 : (ranks <= 4 ? 2 : 3);  // 4^k cells ≥ 4 · ranks
  EXPECT_EQ(h.replicated_refinements(), expected);
  EXPECT_EQ(h.finest().n_global_nodes, 81);
  if (ranks > 1) {  // one cell, no refinement allowed: too few for the ranks
    EXPECT_THROW(DistributedGridHierarchy(MPI_COMM_WORLD, coarse, 0), std::invalid_argument);
  }
}

INSTANTIATE_TEST_SUITE_P(CellTypes, DistributedHierarchyTest,
                         ::testing::Values(Case{grid::CellType::tri3, 4, 3}, Case{grid::CellType::quad4, 3, 3},
                                           Case{grid::CellType::tet4, 2, 2}, Case{grid::CellType::hex8, 2, 2}),
                         [](const auto& info) { return std::string(grid::name(info.param.type)); });

}  // namespace
}  // namespace cmg::parallel
