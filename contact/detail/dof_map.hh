// The numbering of nodes to degrees of freedom, in one place.
//
// Node-major with block size d (1 scalar, 2 or 3 elasticity): the d dofs of
// a node are contiguous, dof = d * node + component, which is what the block
// smoothers of solver/ expect. Everything in contact/ that maps between
// nodes and dofs goes through this class, so that a later parallel version
// (each rank owning a contiguous range of dofs, DESIGN.md) changes it here.
#pragma once

#include <cassert>

namespace cmg::contact {

class DofMap {
 public:
  DofMap(int n_nodes, int block_size) : n_nodes_(n_nodes), block_size_(block_size) {
    assert(block_size >= 1 && block_size <= 3);
  }

  int n_nodes() const { return n_nodes_; }
  int block_size() const { return block_size_; }
  int n_dofs() const { return n_nodes_ * block_size_; }

  int dof(int node, int component) const {
    assert(node >= 0 && node < n_nodes_ && component >= 0 && component < block_size_);
    return block_size_ * node + component;
  }
  int first_dof(int node) const { return block_size_ * node; }
  int node(int dof) const { return dof / block_size_; }
  int component(int dof) const { return dof % block_size_; }

 private:
  int n_nodes_;
  int block_size_;
};

}  // namespace cmg::contact
