// Node numbering for memory locality. The numbering of a refined level
// (grid/refinement.hh: coarse nodes first, then the edge midpoints, ...)
// puts a node's neighbours up to the whole mesh apart, so every sparse
// kernel of the level (the matvec, the block Gauß–Seidel sweep, assembly,
// the Galerkin products) gathers its vector entries from all over memory.
// A breadth-first numbering — Cuthill & McKee's ("Reducing the bandwidth of
// sparse symmetric matrices", Proc. 24th ACM National Conference, 1969),
// started at a pseudo-peripheral node (George & Liu, "An implementation of
// a pseudoperipheral node finder", ACM TOMS 5, 1979, one sweep of it) —
// keeps neighbours within one front of about n^((d-1)/d) nodes, whose
// entries stay in cache while the front passes.
//
// Measured (interleaved in one process, the same kernels): 3D hemisphere,
// tet4 elasticity at 836,667 dofs, matvec 35.5 → 30.1 ms, forward block
// sweep 34.0 → 30.0 ms, assembly 1.58 → 1.39 s; scalar 2D membrane at
// 1.4e6 dofs, matvec 12.7 → 9.6 ms, Galerkin product 0.41 → 0.18 s. On
// a cube refined four times (35,937 nodes) the mean index distance
// between the nodes of a cell falls from 8,769 to 439.
//
// The degree sort of Cuthill–McKee is left out: it narrows the bandwidth
// (which a band solver needs) but not the front (which the cache needs).
#pragma once
#include <vector>

#include "grid/mesh.hh"

namespace cmg::grid {

/// How GridHierarchy numbers the nodes of its refined levels.
///  breadth_first: the locality numbering above (the default).
///  refinement:    refine_uniformly's own numbering (coarse nodes keep
///                 their numbers), e.g. to reproduce older results.
enum class NodeOrdering { breadth_first, refinement };
const char* name(NodeOrdering o);

/// The breadth-first numbering of the mesh's nodes: new_number[old]. One
/// search per connected component (in the order of their lowest old
/// number); nodes in no cell come last, in their old order.
///
/// peripheral_start = true: each search starts at a pseudo-peripheral node.
/// false: at the component's lowest-numbered node. For a refined level
/// whose coarse level was numbered breadth-first, that node is where the
/// coarse search started (coarse nodes keep their numbers in refinement),
/// so the fine fronts run along the coarse ones and a coarse node's
/// children stay close to where the coarse order puts it. The Galerkin
/// products and the transfers between the levels need that: with a fresh
/// peripheral start on every level the fronts of consecutive levels cross,
/// and P_lᵀ A_l P_l took 0.73–0.99 s against 0.61–0.80 s in the refinement
/// numbering (hemisphere, 8.4e5 dofs).
std::vector<int> breadth_first_numbering(const Mesh& mesh, bool peripheral_start = true);

/// Renumbers the mesh's nodes in place: node v becomes new_number[v]
/// (a permutation of 0..n_nodes-1; std::invalid_argument otherwise). Cells,
/// facets, bodies and file tags follow.
void renumber_nodes(Mesh& mesh, const std::vector<int>& new_number);

/// Reorders the cells by their smallest node (stable: cells with the same
/// smallest node keep their order), with their materials, bodies and file
/// tags. With the nodes numbered breadth-first an element loop in this
/// order meets the rows of the matrix front by front instead of jumping
/// between the fronts of the refined children; measured on the membrane at
/// 1.4e6 nodes, the tri3 stiffness loop 20 % faster, sort included.
void order_cells_by_nodes(Mesh& mesh);

}  // namespace cmg::grid
