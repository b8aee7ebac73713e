#include "apps/xdmf_writer.hh"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "apps/hdf5_attribute.hh"
#include "apps/xdmf_text.hh"
#include "grid/bodies.hh"

namespace cmg::apps {
namespace {

using xdmf::check_field_size;
using xdmf::write_text;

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
    if (!write_string_attribute(id_, name, value))
      throw std::runtime_error("cannot write attribute '" + name + "' to '" + path_ + "'");
  }

  void flush() {
    if (H5Fflush(id_, H5F_SCOPE_LOCAL) < 0) throw std::runtime_error("cannot flush HDF5 file '" + path_ + "'");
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
      grids +=
          xdmf::topology(indent, xdmf::topology_name(mesh.cell_type), n_cells, npc, h5_name, prefix + "/mesh/topology");
      grids += xdmf::geometry(indent, n_nodes, h5_name, prefix + "/mesh/geometry");
      for (const Field& f : fields) {
        check_field_size(f, mesh);
        const std::vector<int>& entities = f.center == Field::Center::node ? part.nodes : part.cells;
        std::vector<double> values;
        if (split)
          for (int e : entities)
            values.insert(values.end(), f.values.begin() + std::size_t(e) * f.components,
                          f.values.begin() + std::size_t(e + 1) * f.components);
        const hsize_t n = entities.size();
        file.write(prefix + "/fields/" + f.name, split ? values.data() : f.values.data(), n, f.components,
                   H5T_NATIVE_DOUBLE);
        grids += xdmf::attribute(indent, f, n, h5_name, prefix + "/fields/" + f.name);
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
  x += xdmf::information(mark.run_id, status);
  if (split)
    x += fmt::format("  <Grid Name=\"{}{}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n", name, grid_suffix);
  x += grids;
  if (split) x += "  </Grid>\n";
  x += " </Domain>\n</Xdmf>\n";

  write_text(xdmf_path, x);
}

struct XdmfTimeSeries::Impl {
  std::filesystem::path xdmf_path;
  std::string name, h5_name, run_id, topology;  ///< topology: the body's <Topology> and <Geometry>
  std::string surface_name, surface_topology;
  std::size_t n_surface_points = 0;
  bool has_surface = false;
  std::unique_ptr<H5File> file;
  std::string steps;  ///< the <Grid> of every step written
  int n_steps = 0;
  const grid::Mesh* mesh = nullptr;

  void write_light(const std::string& status, const std::string& suffix) const {
    std::string x = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
    x += xdmf::information(run_id, status);
    x += fmt::format("  <Grid Name=\"{}{}\" GridType=\"Collection\" CollectionType=\"Temporal\">\n", name, suffix);
    x += steps;
    x += "  </Grid>\n </Domain>\n</Xdmf>\n";
    // Written beside and renamed: a reader never sees half a file.
    const std::filesystem::path tmp = xdmf_path.string() + ".tmp";
    write_text(tmp, x);
    std::filesystem::rename(tmp, xdmf_path);
  }
};

XdmfTimeSeries::XdmfTimeSeries(const std::string& directory, const std::string& name, const grid::Mesh& mesh,
                               const std::string& run_id, const SurfaceMesh* surface)
    : impl_(std::make_unique<Impl>()) {
  namespace fs = std::filesystem;
  fs::create_directories(directory);
  Impl& m = *impl_;
  m.name = name;
  m.h5_name = name + ".h5";
  m.xdmf_path = fs::path(directory) / (name + ".xdmf");
  m.run_id = run_id;
  m.mesh = &mesh;
  m.file = std::make_unique<H5File>((fs::path(directory) / m.h5_name).string());
  const int npc = grid::nodes_per_cell(mesh.cell_type);
  m.file->write("/mesh/geometry", mesh.nodes.data()->data(), mesh.nodes.size(), 3, H5T_NATIVE_DOUBLE);
  m.file->write("/mesh/topology", mesh.cells.data(), mesh.n_cells(), npc, H5T_NATIVE_INT);
  m.topology =
      xdmf::topology("   ", xdmf::topology_name(mesh.cell_type), mesh.n_cells(), npc, m.h5_name, "/mesh/topology") +
      xdmf::geometry("   ", mesh.nodes.size(), m.h5_name, "/mesh/geometry");
  if (surface) {
    m.has_surface = true;
    m.surface_name = surface->name;
    m.file->write("/surface/topology", surface->triangles.data()->data(), surface->triangles.size(), 3, H5T_NATIVE_INT);
    m.surface_topology =
        xdmf::topology("   ", "Triangle", surface->triangles.size(), 3, m.h5_name, "/surface/topology");
    int top = -1;
    for (const auto& t : surface->triangles) top = std::max({top, t[0], t[1], t[2]});
    m.n_surface_points = static_cast<std::size_t>(top + 1);
  }
  m.file->flush();
  m.write_light("running", "");
}

XdmfTimeSeries::~XdmfTimeSeries() = default;

int XdmfTimeSeries::n_steps() const { return impl_->n_steps; }

void XdmfTimeSeries::add_step(double time, const std::vector<Field>& fields,
                              const std::vector<grid::Point>& surface_points) {
  Impl& m = *impl_;
  if (!m.file) throw std::logic_error("XdmfTimeSeries::add_step after finish");
  if (m.has_surface != !surface_points.empty() || (m.has_surface && surface_points.size() < m.n_surface_points))
    throw std::logic_error("XdmfTimeSeries::add_step: surface points do not match the surface");
  const int k = m.n_steps;
  const std::string step = fmt::format("/steps/{}", k);
  // The body: the shared mesh, this step's fields.
  const std::string in = m.has_surface ? "  " : "";
  std::string body = fmt::format("{}   <Grid Name=\"{} {}\" GridType=\"Uniform\">\n", in, m.name, k);
  if (!m.has_surface) body += fmt::format("    <Time Value=\"{:.17g}\"/>\n", time);
  body += m.topology;
  for (const Field& f : fields) {
    const std::size_t n = check_field_size(f, *m.mesh);
    m.file->write(step + "/fields/" + f.name, f.values.data(), n, f.components, H5T_NATIVE_DOUBLE);
    body += xdmf::attribute("   ", f, n, m.h5_name, step + "/fields/" + f.name);
  }
  body += "    </Grid>\n";
  if (!m.has_surface) {
    m.steps += body;
  } else {
    m.file->write(step + "/surface/geometry", surface_points.data()->data(), surface_points.size(), 3,
                  H5T_NATIVE_DOUBLE);
    m.steps += fmt::format("   <Grid Name=\"step {}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n", k);
    m.steps += fmt::format("    <Time Value=\"{:.17g}\"/>\n", time);
    m.steps += body;
    m.steps += fmt::format("    <Grid Name=\"{} {}\" GridType=\"Uniform\">\n", m.surface_name, k);
    m.steps += m.surface_topology;
    m.steps += xdmf::geometry("   ", surface_points.size(), m.h5_name, step + "/surface/geometry");
    m.steps += "    </Grid>\n   </Grid>\n";
  }
  ++m.n_steps;
  m.file->flush();  // the steps the light file lists are on disk
  m.write_light("running", "");
}

void XdmfTimeSeries::finish(bool converged) {
  Impl& m = *impl_;
  if (!m.file) return;
  const std::string status = converged ? "converged" : "not converged";
  m.file->attribute("run_id", m.run_id);
  m.file->attribute("status", status);
  m.file.reset();
  m.write_light(status, converged ? "" : " (NOT CONVERGED)");
}

}  // namespace cmg::apps
