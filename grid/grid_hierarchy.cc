#include "grid/grid_hierarchy.hh"

#include <stdexcept>
#include <string>

namespace cmg::grid {

namespace {

/// The refined mesh and the rows of its prolongation in the breadth-first
/// numbering: from pseudo-peripheral nodes on the first refined level, and
/// on the later ones from where the level below started (see
/// breadth_first_numbering), so that the fronts of all refined levels run
/// alike; the cells then in the order of their smallest node.
void renumber(RefinedMesh& r, bool first_refined_level) {
  const std::vector<int> new_number = breadth_first_numbering(r.mesh, first_refined_level);
  renumber_nodes(r.mesh, new_number);
  order_cells_by_nodes(r.mesh);
  const NodeMatrix& P = r.prolongation;
  const int n = static_cast<int>(P.rows());
  std::vector<int> old_of(n);
  for (int v = 0; v < n; ++v) old_of[new_number[v]] = v;
  NodeMatrix Q(P.rows(), P.cols());
  Q.reserve(P.nonZeros());
  for (int i = 0; i < n; ++i) {
    Q.startVec(i);
    for (NodeMatrix::InnerIterator it(P, old_of[i]); it; ++it) Q.insertBack(i, it.col()) = it.value();
  }
  Q.finalize();
  r.prolongation = std::move(Q);
}

}  // namespace

GridHierarchy::GridHierarchy(Mesh coarse, int n_refinements, const BoundaryProjector* projector, TetRefinement tet_rule,
                             NodeOrdering ordering) {
  if (n_refinements < 0)
    throw std::invalid_argument("GridHierarchy: negative number of refinements (" + std::to_string(n_refinements) +
                                ")");
  levels_.reserve(n_refinements + 1);
  prolongations_.reserve(n_refinements + 1);
  levels_.push_back(std::move(coarse));
  prolongations_.emplace_back();
  for (int l = 1; l <= n_refinements; ++l) {
    RefinedMesh r = refine_uniformly(levels_.back(), projector, tet_rule);
    if (ordering == NodeOrdering::breadth_first) renumber(r, l == 1);
    levels_.push_back(std::move(r.mesh));
    prolongations_.push_back(std::move(r.prolongation));
  }
}

const Mesh& GridHierarchy::level(int l) const {
  if (l < 0 || l >= n_levels())
    throw std::out_of_range("GridHierarchy::level: level " + std::to_string(l) + " outside 0.." +
                            std::to_string(n_levels() - 1));
  return levels_[l];
}

const NodeMatrix& GridHierarchy::prolongation(int l) const {
  if (l < 1 || l >= n_levels())
    throw std::out_of_range("GridHierarchy::prolongation: level " + std::to_string(l) + " outside 1.." +
                            std::to_string(n_levels() - 1));
  return prolongations_[l];
}

}  // namespace cmg::grid
