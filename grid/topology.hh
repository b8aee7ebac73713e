// Connectivity beyond cells -> nodes: the local edges and faces of the
// reference cells (gmsh numbering), global edge and face numberings of a mesh,
// and the matching of boundary facets to the cells they bound.
//
// Global numberings are built by sorting keys (not by maps), so they cost
// O(n log n) with small constants and are reproducible: edge e is the e-th
// smallest (min node, max node) pair, face f the f-th smallest sorted node
// tuple. Lookups are binary searches.
#pragma once

#include <array>
#include <vector>

#include "grid/mesh.hh"

namespace cmg::grid {

/// Local edges of the reference cell, as pairs of local node indices.
int n_cell_edges(CellType t);
std::array<int, 2> cell_edge(CellType t, int e);

/// Local facets of the reference cell (edges in 2D, faces in 3D), as local
/// node lists ordered so that the facet normal (right-hand rule; in 2D the
/// normal (dy, -dx)) points out of a positively oriented cell. Writes
/// nodes_per_facet(facet_type(t)) indices and returns that count.
int n_cell_facets(CellType t);
int cell_facet(CellType t, int f, int* local_nodes);

/// Unique edges of a mesh. edges[e] = {a, b} with a < b, sorted
/// lexicographically; cell_edges[c * n_cell_edges + k] = global id of local
/// edge k of cell c.
struct EdgeNumbering {
  std::vector<std::array<int, 2>> edges;
  std::vector<int> cell_edges;
  int n_edges() const { return static_cast<int>(edges.size()); }
  /// Global id of the edge {a, b} (either order), -1 if it is not an edge.
  int find(int a, int b) const;
};
EdgeNumbering number_edges(const Mesh& mesh);

/// Unique quadrilateral faces of a hex8 mesh (only those are refined with a
/// face centre). keys[f] = the face's nodes sorted ascending (lexicographic
/// order over faces); cell_faces[c * 6 + k] = global id of local facet k.
struct FaceNumbering {
  std::vector<std::array<int, 4>> keys;
  std::vector<int> cell_faces;
  int n_faces() const { return static_cast<int>(keys.size()); }
  /// Global id of the quad face with these nodes (any order), -1 if none.
  int find(std::array<int, 4> nodes) const;
};
FaceNumbering number_quad_faces(const Mesh& mesh);

/// For each boundary facet the cell it bounds and the local facet index
/// (the first such cell if an interface facet bounds two). Throws
/// std::runtime_error naming the facet if it is no face of any cell.
struct FacetCells {
  std::vector<int> cell;
  std::vector<int> local_facet;
  std::vector<int> n_cells;  ///< cells the facet bounds: 1 on the boundary, 2 inside the mesh
};
FacetCells match_facets_to_cells(const Mesh& mesh);

/// Reorder the nodes of each tagged facet so that its normal points out of
/// the cell it bounds (gmsh orients boundary elements along the CAD entity,
/// which may point inwards). Requires positively oriented cells.
void orient_facets_outward(Mesh& mesh);

}  // namespace cmg::grid
