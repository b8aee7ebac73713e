// The grid hierarchy of a parallel run (DESIGN.md, "Room for what comes
// next", MPI): the coarse mesh is partitioned by cells (METIS's dual-graph
// partitioning on rank 0, broadcast), and every rank then refines its own
// cells plus two layers of ghost cells — so prolongations stay local and no
// mesh is ever held whole above the coarse level.
//
// Why two ghost layers: a rank assembles the complete rows of its own nodes
// with the serial assembler (contact/assembly.hh) on its local mesh. A row
// needs every cell around the node (one layer); its Dirichlet elimination
// needs the boundary facets around every neighbour of the node (the second).
// Then no matrix entry is communicated, the preallocation is exact, and the
// rows are those of the serial assembly.
//
// Ownership and numbering: a node belongs to the lowest rank that owns a
// cell containing it. The two layers make this decision local for every node
// of an owned cell. Owned nodes come first in a rank's local numbering and
// get the global numbers first_node, first_node + 1, ... (prefix sums over
// the ranks, node-major dofs: global dof = global node · d + component).
// Copies learn their global numbers (and their owner's coordinates, so that
// curved-boundary projections can never disagree) from a rendezvous: each
// node has a key — its coarse-mesh index on the coarsest level, the sorted
// global numbers of its parents (its row of the prolongation) above — and
// the key's hash names the rank that matches owners with copies
// (two MPI_Alltoallv).
//
// If the coarse mesh has fewer cells than min_cells_per_rank · ranks, it is
// refined on every rank first (replicated_refinements() times) and that
// level is partitioned; the distributed hierarchy then starts there.
#pragma once

#include <mpi.h>

#include <vector>

#include "grid/mesh.hh"
#include "grid/refinement.hh"

namespace cmg::grid {
class BoundaryProjector;
}

namespace cmg::parallel {

/// One level on one rank.
struct DistributedLevel {
  /// Owned cells first, then ghost cells; owned nodes first, then copies.
  grid::Mesh mesh;
  int n_owned_cells = 0;
  int n_owned_nodes = 0;
  std::vector<int> cell_owner;    ///< rank owning each local cell
  std::vector<long> node_global;  ///< global number of each local node
  long first_node = 0;            ///< global number of the first owned node
  long n_global_nodes = 0;
  long n_global_cells = 0;
  /// Level below → this level, local numbering on both sides (rows: local
  /// nodes of this level); complete in the rows of owned nodes. Empty on the
  /// coarsest distributed level.
  grid::NodeMatrix prolongation;
};

class DistributedGridHierarchy {
 public:
  /// Every rank passes the same coarse mesh (read on every rank: it is
  /// small). n_refinements ≥ 0 counts from that mesh, as in
  /// grid::GridHierarchy. The projector is lent and used only here.
  /// Throws std::invalid_argument for n_refinements < 0 or a coarse mesh too
  /// small for the ranks even after n_refinements refinements.
  DistributedGridHierarchy(MPI_Comm comm, const grid::Mesh& coarse, int n_refinements,
                           const grid::BoundaryProjector* projector = nullptr,
                           grid::TetRefinement tet_rule = grid::TetRefinement::shortest_diagonal,
                           int min_cells_per_rank = 1);

  MPI_Comm comm() const { return comm_; }
  int rank() const { return rank_; }
  int n_ranks() const { return n_ranks_; }
  /// Distributed levels: serial levels replicated_refinements() .. n_refinements.
  int n_levels() const { return static_cast<int>(levels_.size()); }
  int replicated_refinements() const { return replicated_; }
  const DistributedLevel& level(int l) const { return levels_.at(l); }
  const DistributedLevel& finest() const { return levels_.back(); }

 private:
  MPI_Comm comm_;
  int rank_ = 0, n_ranks_ = 1, replicated_ = 0;
  std::vector<DistributedLevel> levels_;
};

/// The cell partition of a mesh into n_parts parts (METIS_PartMeshDual,
/// facet neighbours; every part non-empty for n_cells ≥ n_parts). Serial:
/// called on one rank.
std::vector<int> partition_cells(const grid::Mesh& mesh, int n_parts);

/// Gathers nodal values of the owned nodes (n_owned_nodes · components,
/// node-major) to rank 0, ordered by global node number, with the nodes'
/// coordinates. On other ranks both outputs are empty. Collective.
void gather_nodal(const DistributedGridHierarchy& h, int level, const std::vector<double>& owned_values, int components,
                  std::vector<double>& values, std::vector<grid::Point>& coordinates);

}  // namespace cmg::parallel
