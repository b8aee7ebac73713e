#include "apps/xdmf_writer.hh"

#include <fmt/format.h>
#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "grid/bodies.hh"

namespace cmg::apps {
namespace {

const char* xdmf_topology(grid::CellType t) {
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

class H5File {
 public:
  explicit H5File(const std::string& path) : path_(path) {
    id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (id_ < 0) throw std::runtime_error("cannot create HDF5 file '" + path + "'");
  }
  ~H5File() {
    if (id_ >= 0) H5Fclose(id_);
  }
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;

  void attribute(const std::string& name, const std::string& value) {
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, value.size() + 1);
    H5Tset_strpad(type, H5T_STR_NULLTERM);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t attr = H5Acreate2(id_, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
    herr_t status = attr >= 0 ? H5Awrite(attr, type, value.c_str()) : -1;
    if (attr >= 0) H5Aclose(attr);
    H5Sclose(space);
    H5Tclose(type);
    if (status < 0) throw std::runtime_error("cannot write attribute '" + name + "' to '" + path_ + "'");
  }

  template <class T>
  void write(const std::string& name, const T* data, hsize_t rows, hsize_t cols, hid_t type) {
    hsize_t dims[2] = {rows, cols};
    hid_t space = H5Screate_simple(2, dims, nullptr);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t set = H5Dcreate2(id_, name.c_str(), type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    herr_t status = set >= 0 ? H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : -1;
    if (set >= 0) H5Dclose(set);
    H5Pclose(lcpl);
    H5Sclose(space);
    if (status < 0) throw std::runtime_error("cannot write dataset '" + name + "' to '" + path_ + "'");
  }

 private:
  std::string path_;
  hid_t id_ = -1;
};

}  // namespace

bool xdmf_output_available() { return true; }

void write_xdmf(const std::string& directory, const std::string& name, const grid::Mesh& mesh,
                const std::vector<Field>& fields, const OutputMark& mark) {
  namespace fs = std::filesystem;
  fs::create_directories(directory);
  const std::string h5_name = name + ".h5";
  const fs::path h5_path = fs::path(directory) / h5_name;
  const fs::path xdmf_path = fs::path(directory) / (name + ".xdmf");
  const std::string status = mark.converged ? "converged" : "not converged";
  const std::string grid_suffix = mark.converged ? "" : " (NOT CONVERGED)";

  // One Uniform grid for a mesh without bodies (the file layout of earlier
  // versions); with bodies, a spatial collection of one grid per body, each
  // with its own local node numbering (ParaView shows them as blocks).
  const bool split = mesh.n_bodies() > 1;
  const int npc = grid::nodes_per_cell(mesh.cell_type);
  std::string grids;
  try {
    H5File file(h5_path.string());
    file.attribute("run_id", mark.run_id);
    file.attribute("status", status);
    for (int b = 0; b < mesh.n_bodies(); ++b) {
      const grid::BodyPart part = grid::body_part(mesh, b);
      const std::string prefix = split ? fmt::format("/bodies/{}", b) : std::string();
      const hsize_t n_nodes = part.nodes.size(), n_cells = part.cells.size();
      std::vector<int> local(split ? mesh.n_nodes() : 0, -1);
      for (std::size_t i = 0; i < part.nodes.size() && split; ++i) local[part.nodes[i]] = static_cast<int>(i);
      std::vector<grid::Point> nodes;
      std::vector<int> cells;
      if (split) {
        for (int v : part.nodes) nodes.push_back(mesh.nodes[v]);
        for (int c : part.cells)
          for (int k = 0; k < npc; ++k) cells.push_back(local[mesh.cell_node(c, k)]);
      }
      const grid::Point* xyz = split ? nodes.data() : mesh.nodes.data();
      const int* topo = split ? cells.data() : mesh.cells.data();
      file.write(prefix + "/mesh/geometry", xyz->data(), n_nodes, 3, H5T_NATIVE_DOUBLE);
      file.write(prefix + "/mesh/topology", topo, n_cells, npc, H5T_NATIVE_INT);
      const std::string indent = split ? "  " : "";
      grids += fmt::format("{}  <Grid Name=\"{}\" GridType=\"Uniform\">\n", indent,
                           (split ? mesh.bodies[b].name : name) + grid_suffix);
      grids += fmt::format(
          "{0}   <Topology TopologyType=\"{1}\" NumberOfElements=\"{2}\">\n{0}    <DataItem Dimensions=\"{2} {3}\" "
          "NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">{4}:{5}/mesh/topology</DataItem>\n{0}   </Topology>\n",
          indent, xdmf_topology(mesh.cell_type), n_cells, npc, h5_name, prefix);
      grids += fmt::format(
          "{0}   <Geometry GeometryType=\"XYZ\">\n{0}    <DataItem Dimensions=\"{1} 3\" NumberType=\"Float\" "
          "Precision=\"8\" Format=\"HDF\">{2}:{3}/mesh/geometry</DataItem>\n{0}   </Geometry>\n",
          indent, n_nodes, h5_name, prefix);
      for (const Field& f : fields) {
        const bool at_nodes = f.center == Field::Center::node;
        const std::size_t n_all = at_nodes ? mesh.nodes.size() : mesh.n_cells();
        if (f.values.size() != n_all * f.components)
          throw std::logic_error(
              fmt::format("field '{}' has {} values, expected {}", f.name, f.values.size(), n_all * f.components));
        const std::vector<int>& entities = at_nodes ? part.nodes : part.cells;
        std::vector<double> values;
        if (split)
          for (int e : entities)
            values.insert(values.end(), f.values.begin() + std::size_t(e) * f.components,
                          f.values.begin() + std::size_t(e + 1) * f.components);
        const hsize_t n = entities.size();
        file.write(prefix + "/fields/" + f.name, split ? values.data() : f.values.data(), n, f.components,
                   H5T_NATIVE_DOUBLE);
        const char* type = f.components == 1   ? "Scalar"
                           : f.components == 3 ? "Vector"
                           : f.components == 6 ? "Tensor6"
                                               : "Matrix";
        grids += fmt::format(
            "{0}   <Attribute Name=\"{1}\" AttributeType=\"{2}\" Center=\"{3}\">\n{0}    <DataItem Dimensions=\"{4} "
            "{5}\" "
            "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{6}:{7}/fields/{1}</DataItem>\n{0}   </Attribute>\n",
            indent, f.name, type, at_nodes ? "Node" : "Cell", n, f.components, h5_name, prefix);
      }
      grids += indent + "  </Grid>\n";
    }
  } catch (...) {
    std::error_code ec;
    fs::remove(h5_path, ec);
    throw;
  }

  std::string x;
  x += "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  x += fmt::format("  <Information Name=\"run_id\" Value=\"{}\"/>\n  <Information Name=\"status\" Value=\"{}\"/>\n",
                   mark.run_id, status);
  if (split)
    x += fmt::format("  <Grid Name=\"{}{}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n", name, grid_suffix);
  x += grids;
  if (split) x += "  </Grid>\n";
  x += " </Domain>\n</Xdmf>\n";

  std::ofstream out(xdmf_path);
  out << x;
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + xdmf_path.string() + "'");
}

}  // namespace cmg::apps
