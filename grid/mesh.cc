#include "grid/mesh.hh"

#include <stdexcept>

namespace cmg::grid {

int cell_dimension(CellType t) {
  switch (t) {
    case CellType::tri3:
    case CellType::quad4:
      return 2;
    case CellType::tet4:
    case CellType::hex8:
      return 3;
  }
  throw std::invalid_argument("cell_dimension: unknown CellType");
}

int nodes_per_cell(CellType t) {
  switch (t) {
    case CellType::tri3:
      return 3;
    case CellType::quad4:
    case CellType::tet4:
      return 4;
    case CellType::hex8:
      return 8;
  }
  throw std::invalid_argument("nodes_per_cell: unknown CellType");
}

FacetType facet_type(CellType t) {
  switch (t) {
    case CellType::tri3:
    case CellType::quad4:
      return FacetType::line2;
    case CellType::tet4:
      return FacetType::tri3;
    case CellType::hex8:
      return FacetType::quad4;
  }
  throw std::invalid_argument("facet_type: unknown CellType");
}

int nodes_per_facet(FacetType t) {
  switch (t) {
    case FacetType::line2:
      return 2;
    case FacetType::tri3:
      return 3;
    case FacetType::quad4:
      return 4;
  }
  throw std::invalid_argument("nodes_per_facet: unknown FacetType");
}

const char* name(CellType t) {
  switch (t) {
    case CellType::tri3:
      return "tri3";
    case CellType::quad4:
      return "quad4";
    case CellType::tet4:
      return "tet4";
    case CellType::hex8:
      return "hex8";
  }
  return "unknown";
}

const char* name(FacetType t) {
  switch (t) {
    case FacetType::line2:
      return "line2";
    case FacetType::tri3:
      return "tri3";
    case FacetType::quad4:
      return "quad4";
  }
  return "unknown";
}

int Mesh::n_cells() const { return static_cast<int>(cells.size()) / nodes_per_cell(cell_type); }

int Mesh::n_facets() const { return static_cast<int>(facets.size()) / nodes_per_facet(facet_type(cell_type)); }

namespace {
std::string label(const std::vector<std::size_t>& tags, int i, const char* tagged, const char* untagged) {
  if (i >= 0 && std::size_t(i) < tags.size()) return std::string(tagged) + " " + std::to_string(tags[i]);
  return std::string(untagged) + " index " + std::to_string(i);
}
}  // namespace

std::string node_label(const Mesh& mesh, int v) { return label(mesh.node_file_tag, v, "node", "node"); }
std::string cell_label(const Mesh& mesh, int c) { return label(mesh.cell_file_tag, c, "element", "cell"); }
std::string facet_label(const Mesh& mesh, int f) { return label(mesh.facet_file_tag, f, "element", "facet"); }

}  // namespace cmg::grid
