#include "grid/grid_hierarchy.hh"

#include <stdexcept>
#include <string>

namespace cmg::grid {

GridHierarchy::GridHierarchy(Mesh coarse, int n_refinements, const BoundaryProjector* projector,
                             TetRefinement tet_rule) {
  if (n_refinements < 0)
    throw std::invalid_argument("GridHierarchy: negative number of refinements (" + std::to_string(n_refinements) +
                                ")");
  levels_.reserve(n_refinements + 1);
  prolongations_.reserve(n_refinements + 1);
  levels_.push_back(std::move(coarse));
  prolongations_.emplace_back();
  for (int l = 1; l <= n_refinements; ++l) {
    RefinedMesh r = refine_uniformly(levels_.back(), projector, tet_rule);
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
