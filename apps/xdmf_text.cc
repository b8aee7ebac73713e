#include "apps/xdmf_text.hh"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

namespace cmg::apps::xdmf {
namespace {

const char* attribute_type(int components) {
  return components == 1 ? "Scalar" : components == 3 ? "Vector" : components == 6 ? "Tensor6" : "Matrix";
}

}  // namespace

const char* topology_name(grid::CellType t) {
  switch (t) {
    case grid::CellType::tri3:
      return "Triangle";
    case grid::CellType::quad4:
      return "Quadrilateral";
    case grid::CellType::tet4:
      return "Tetrahedron";
    case grid::CellType::hex8:
      return "Hexahedron";
  }
  return "Mixed";
}

std::string topology(const std::string& indent, const char* type, std::size_t n_cells, int per_cell,
                     const std::string& h5_name, const std::string& dataset, int precision) {
  return fmt::format(
      "{0}   <Topology TopologyType=\"{1}\" NumberOfElements=\"{2}\">\n{0}    <DataItem Dimensions=\"{2} {3}\" "
      "NumberType=\"Int\" Precision=\"{6}\" Format=\"HDF\">{4}:{5}</DataItem>\n{0}   </Topology>\n",
      indent, type, n_cells, per_cell, h5_name, dataset, precision);
}

std::string geometry(const std::string& indent, std::size_t n_nodes, const std::string& h5_name,
                     const std::string& dataset) {
  return fmt::format(
      "{0}   <Geometry GeometryType=\"XYZ\">\n{0}    <DataItem Dimensions=\"{1} 3\" NumberType=\"Float\" "
      "Precision=\"8\" Format=\"HDF\">{2}:{3}</DataItem>\n{0}   </Geometry>\n",
      indent, n_nodes, h5_name, dataset);
}

std::string attribute(const std::string& indent, const Field& f, std::size_t n, const std::string& h5_name,
                      const std::string& dataset) {
  return fmt::format(
      "{0}   <Attribute Name=\"{1}\" AttributeType=\"{2}\" Center=\"{3}\">\n{0}    <DataItem Dimensions=\"{4} "
      "{5}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{6}:{7}</DataItem>\n{0}   </Attribute>\n",
      indent, f.name, attribute_type(f.components), f.center == Field::Center::node ? "Node" : "Cell", n, f.components,
      h5_name, dataset);
}

std::string information(const std::string& run_id, const std::string& status) {
  return fmt::format("  <Information Name=\"run_id\" Value=\"{}\"/>\n  <Information Name=\"status\" Value=\"{}\"/>\n",
                     run_id, status);
}

std::size_t check_field_size(const Field& f, const grid::Mesh& mesh) {
  const std::size_t n = f.center == Field::Center::node ? mesh.nodes.size() : mesh.n_cells();
  if (f.values.size() != n * f.components)
    throw std::logic_error(
        fmt::format("field '{}' has {} values, expected {}", f.name, f.values.size(), n * f.components));
  return n;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
}

}  // namespace cmg::apps::xdmf
