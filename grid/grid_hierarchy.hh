// The multigrid hierarchy: a coarse mesh and its uniform refinements
// (refine_uniformly: red refinement, Bey's rule for tetrahedra) with the node
// prolongations between consecutive levels. This is what solver/ receives as
// P_l (scalar, node level; the vector-valued P_l is its Kronecker product
// with the d x d identity, node-major).
//
// The refined levels are numbered breadth-first for memory locality
// (grid/node_ordering.hh); the coarse mesh keeps the numbering it came with.
//
// Ownership: the hierarchy owns all meshes and matrices. The projector is
// lent and used only inside the constructor (curved boundaries are resolved
// then), so it may be destroyed afterwards.
#pragma once

#include <vector>

#include "grid/mesh.hh"
#include "grid/node_ordering.hh"
#include "grid/refinement.hh"

namespace cmg::grid {

class BoundaryProjector;

class GridHierarchy {
 public:
  /// n_refinements >= 0 (std::invalid_argument otherwise).
  GridHierarchy(Mesh coarse, int n_refinements, const BoundaryProjector* projector = nullptr,
                TetRefinement tet_rule = TetRefinement::shortest_diagonal,
                NodeOrdering ordering = NodeOrdering::breadth_first);

  int n_levels() const { return static_cast<int>(levels_.size()); }  ///< n_refinements + 1
  const Mesh& level(int l) const;                                    ///< 0 = coarse
  const Mesh& finest() const { return levels_.back(); }
  /// l >= 1: level l-1 -> level l (rows: nodes of level l).
  const NodeMatrix& prolongation(int l) const;

 private:
  std::vector<Mesh> levels_;
  std::vector<NodeMatrix> prolongations_;  // [0] unused (empty)
};

}  // namespace cmg::grid
