// The sparsity pattern of a P1/Q1 stiffness matrix, built straight from the
// mesh: two dofs couple iff their nodes share a cell.
//
// Built without triplet lists (at 1e6 dofs a triplet list of 3D elasticity
// holds ~45e6 entries, several times the final matrix): node -> cells
// adjacency, per node a marker-based union of the cells' nodes, sorted; then
// each node pair expands to a d×d block of dofs. Every row of a node has the
// same column structure, which the assembly uses to find an entry as
// row_start + d * (position of the neighbour node) + component.
#pragma once

#include <vector>

#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::contact {

/// Nodes sharing a cell with each node, sorted, the node itself included.
struct NodeGraph {
  std::vector<int> offsets;    ///< n_nodes + 1
  std::vector<int> neighbors;  ///< offsets.back() entries

  int n_nodes() const { return static_cast<int>(offsets.size()) - 1; }
  int degree(int node) const { return offsets[node + 1] - offsets[node]; }
  /// Position of `other` within the neighbours of `node` (0-based), -1 if absent.
  int position(int node, int other) const;
};

/// Cells containing each node: offsets (n_nodes + 1) and cell ids.
struct NodeCells {
  std::vector<int> offsets;
  std::vector<int> cells;
};
NodeCells node_cells(const grid::Mesh& mesh);

NodeGraph node_graph(const grid::Mesh& mesh);

/// The block pattern of the graph: n_nodes*d square, compressed, sorted
/// columns, all values zero.
solver::Matrix block_pattern(const NodeGraph& graph, int block_size);

/// block_pattern(node_graph(mesh), block_size). Bind the result to a new
/// variable or swap() it in: Eigen 3.4's SparseMatrix copies on assignment.
solver::Matrix stiffness_pattern(const grid::Mesh& mesh, int block_size);

}  // namespace cmg::contact
