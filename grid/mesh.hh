// An unstructured conforming mesh of one cell type (tri3, quad4, tet4, hex8),
// with material ids on cells and boundary tags on boundary facets, as read
// from gmsh physical groups.
//
// Node coordinates are always stored with three components (z = 0 in 2D).
// The mesh owns plain arrays only; connectivity beyond cells -> nodes is
// computed where needed (see topology.hh), so that a later parallel version
// can hold just a rank's part plus ghosts.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

namespace cmg::grid {

enum class CellType { tri3, quad4, tet4, hex8 };
enum class FacetType { line2, tri3, quad4 };

int cell_dimension(CellType t);
int nodes_per_cell(CellType t);
FacetType facet_type(CellType t);
int nodes_per_facet(FacetType t);
const char* name(CellType t);
const char* name(FacetType t);

using Point = std::array<double, 3>;

/// Which gmsh geometric entity a boundary facet lies on (for projecting
/// refined nodes back onto curved CAD). dim = -1: unknown (e.g. a .msh file
/// without geometry).
struct GeometricEntity {
  int dim = -1;
  int tag = -1;
};

/// One body of a mesh assembled from several (see grid/bodies.hh).
struct BodyInfo {
  std::string name;    ///< as given by the user; prefixes its physical names ("name/...")
  std::string source;  ///< the file it came from (for error messages)
};

struct Mesh {
  int dim = 0;  ///< spatial dimension 2 or 3 (= cell dimension)
  CellType cell_type = CellType::tri3;
  std::vector<Point> nodes;
  std::vector<int> cells;                     ///< n_cells * nodes_per_cell, gmsh node ordering
  std::vector<int> cell_material;             ///< material id (gmsh physical tag) per cell
  std::vector<int> facets;                    ///< tagged boundary facets, n_facets * nodes_per_facet,
                                              ///< oriented outward (see orient_facets_outward)
  std::vector<int> facet_tag;                 ///< boundary tag (gmsh physical tag) per facet
  std::vector<GeometricEntity> facet_entity;  ///< gmsh entity per facet (may be empty)
  std::map<std::string, int> material_names;  ///< physical name -> material id
  std::map<std::string, int> boundary_names;  ///< physical name -> boundary tag
  /// Physical names of groups of dimension < dim − 1 (curves and points in
  /// 3D, points in 2D) -> their dimension: not read, kept for messages.
  std::map<std::string, int> lower_dimensional_names;
  std::string source;  ///< file it came from (for error messages)
  /// Several disjoint bodies (merge_bodies, label_connected_bodies): their
  /// names and the body index of every node and cell. All three empty for a
  /// mesh that is not split into bodies; refinement keeps them (children
  /// belong to their parent's body).
  std::vector<BodyInfo> bodies;
  std::vector<int> node_body;
  std::vector<int> cell_body;
  /// The file's gmsh node and element tags of the nodes, cells and facets,
  /// for messages (a user finds tag 1207 in the .msh, not internal index 5).
  /// Empty when the mesh was not read from a file; refinement drops them
  /// (new nodes have no tag). See node_label / cell_label / facet_label.
  std::vector<std::size_t> node_file_tag;
  std::vector<std::size_t> cell_file_tag;
  std::vector<std::size_t> facet_file_tag;

  int n_nodes() const { return static_cast<int>(nodes.size()); }
  int n_cells() const;
  int n_facets() const;
  int n_bodies() const { return bodies.empty() ? 1 : static_cast<int>(bodies.size()); }
  int cell_node(int c, int k) const { return cells[c * nodes_per_cell(cell_type) + k]; }
  int facet_node(int f, int k) const { return facets[f * nodes_per_facet(facet_type(cell_type)) + k]; }
};

/// "node 1207" (the file's tag) if the mesh has node tags, else "node index 5".
std::string node_label(const Mesh& mesh, int v);
/// "element 88" (the file's tag) if the mesh has cell tags, else "cell index 3".
std::string cell_label(const Mesh& mesh, int c);
/// "element 12" (the file's tag) if the mesh has facet tags, else "facet index 3".
std::string facet_label(const Mesh& mesh, int f);

}  // namespace cmg::grid
