// Geometry of mesh cells: Jacobians of the reference map at the corners,
// volumes, and the sanity checks a mesh must pass before anything is
// assembled on it (validate_mesh).
//
// A cell is valid if det J > 0 at every corner (for simplices J is constant;
// for quad4/hex8 positivity at the corners is the usual practical test, see
// e.g. Knupp, "Algebraic mesh quality metrics", SIAM J. Sci. Comput. 23
// (2001)). In 2D only the x,y coordinates enter.
#pragma once

#include <utility>
#include <vector>

#include "grid/mesh.hh"

namespace cmg::grid {

/// Connected components of the cells (joined through shared nodes): a
/// component index per node, the smallest node of the component (-1 for
/// nodes of no cell).
std::vector<int> node_components(const Mesh& mesh);

/// det J of the reference map at each corner of cell c (nodes_per_cell values).
void corner_jacobian_determinants(const Mesh& mesh, int c, double* det);

/// Volume (area in 2D) of cell c, by Gauss quadrature exact for det J.
double cell_volume(const Mesh& mesh, int c);

/// Mean length of the first edge of each cell: the length scale used for the
/// degeneracy tolerance.
double typical_cell_size(const Mesh& mesh);

/// 2D only: if every cell is negatively oriented (a clockwise gmsh surface),
/// reverse the node order of all cells and return true. Mixed orientation is
/// left for validate_mesh to report.
bool orient_cells_counterclockwise(Mesh& mesh);

/// The shortest edge of any cell (0 without cells).
double shortest_cell_edge(const Mesh& mesh);

/// Nodes closer than this are one point: 1e-8 * shortest_cell_edge (no two
/// nodes of a valid cell are that close).
double coincidence_tolerance(const Mesh& mesh);

/// All pairs (a, b), a < b, of distinct nodes within `tolerance` of each
/// other, sorted; O(n log n) (a sort on cells of width `tolerance`).
std::vector<std::pair<int, int>> find_coincident_nodes(const Mesh& mesh, double tolerance);

/// Throws std::runtime_error naming mesh.source if the arrays are
/// inconsistent (sizes, node indices), a coordinate is NaN or infinite
/// (naming the node), a cell is inverted or degenerate: det J <= 1e-12 *
/// typical_cell_size^dim at a corner (naming the cell, the corner and the
/// nodes with their coordinates), or two distinct nodes of one connected
/// component of the cells coincide (find_coincident_nodes with
/// coincidence_tolerance: a slit; naming both nodes and the point).
/// Coincident nodes of different components (two bodies touching, the sides
/// of a mortar interface) are accepted. Cells and nodes are named by the
/// file's tags where the mesh has them (node_label, cell_label).
void validate_mesh(const Mesh& mesh);

}  // namespace cmg::grid
