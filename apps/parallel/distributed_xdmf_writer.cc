#include "apps/parallel/distributed_xdmf_writer.hh"

#include <fmt/format.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "apps/hdf5_attribute.hh"
#include "apps/xdmf_text.hh"
#include "parallel/distributed_system.hh"

#ifndef H5_HAVE_PARALLEL
#error "contactmg-mpi's writer needs the parallel HDF5 (Debian: libhdf5-openmpi-dev)"
#endif

namespace cmg::apps::mpi {
namespace {

/// True on every rank if `ok` holds on every rank.
bool all_ok(MPI_Comm comm, bool ok) {
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, comm);
  return all == 1;
}

/// An HDF5 file opened for MPI-IO by every rank of comm.
class ParallelH5File {
 public:
  ParallelH5File(MPI_Comm comm, const std::string& path) : comm_(comm), path_(path) {
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL);
    id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    H5Pclose(fapl);
    if (!all_ok(comm, id_ >= 0)) {
      if (id_ >= 0) H5Fclose(id_);
      id_ = -1;
      throw std::runtime_error("cannot create HDF5 file '" + path + "' (on some rank)");
    }
    xfer_ = H5Pcreate(H5P_DATASET_XFER);
    H5Pset_dxpl_mpio(xfer_, H5FD_MPIO_COLLECTIVE);
  }
  ~ParallelH5File() {
    if (xfer_ >= 0) H5Pclose(xfer_);
    if (id_ >= 0) H5Fclose(id_);
  }
  ParallelH5File(const ParallelH5File&) = delete;
  ParallelH5File& operator=(const ParallelH5File&) = delete;

  /// The same string attribute on the root, written by every rank.
  void attribute(const std::string& name, const std::string& value) {
    check(write_string_attribute(id_, name, value), "attribute '" + name + "'");
  }

  /// Dataset `name` of global_rows × cols; this rank's `rows` rows from `first_row`.
  template <class T>
  void write(const std::string& name, const T* data, hsize_t first_row, hsize_t rows, hsize_t global_rows, hsize_t cols,
             hid_t type) {
    // A rank whose rows do not fit would fail inside the collective write
    // while the others wait in it: agreed on before.
    check(first_row + rows <= global_rows,
          fmt::format("dataset '{}' (rows {}..{} of {})", name, first_row, first_row + rows, global_rows));
    hsize_t dims[2] = {global_rows, cols};
    hid_t file_space = H5Screate_simple(2, dims, nullptr);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t set = H5Dcreate2(id_, name.c_str(), type, file_space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t mem_dims[2] = {rows, cols};
    hid_t mem_space = H5Screate_simple(2, mem_dims, nullptr);
    herr_t status = set >= 0 ? 0 : -1;
    if (rows > 0) {
      hsize_t start[2] = {first_row, 0}, count[2] = {rows, cols};
      if (status >= 0) status = H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr);
    } else {  // a rank without rows still takes part in the collective write
      H5Sselect_none(file_space);
      H5Sselect_none(mem_space);
    }
    if (status >= 0) status = H5Dwrite(set, type, mem_space, file_space, xfer_, data);
    H5Sclose(mem_space);
    if (set >= 0) H5Dclose(set);
    H5Pclose(lcpl);
    H5Sclose(file_space);
    check(status >= 0, "dataset '" + name + "'");
  }

  /// Collective close; throws on every rank if it failed on any.
  void close() {
    H5Pclose(xfer_);
    xfer_ = -1;
    const herr_t status = H5Fclose(id_);
    id_ = -1;
    if (!all_ok(comm_, status >= 0)) throw std::runtime_error("cannot close HDF5 file '" + path_ + "'");
  }

 private:
  void check(bool ok, const std::string& what) const {
    if (!all_ok(comm_, ok)) throw std::runtime_error("cannot write " + what + " to '" + path_ + "' (on some rank)");
  }
  MPI_Comm comm_;
  std::string path_;
  hid_t id_ = -1, xfer_ = -1;
};

/// The rows one grid of the file writes: a body's owned nodes and cells
/// (all of them without bodies), the global rows they take, and the cells'
/// nodes in the grid's global numbering (64-bit: readable past 2³¹ nodes).
struct GridRows {
  std::vector<int> nodes, cells;  ///< local numbers, owned only
  hsize_t first_node = 0, n_nodes = 0, first_cell = 0, n_cells = 0;
  std::vector<long long> topology;
};

/// first = Σ of `count` over the lower ranks; total over all.
void prefix_sum(MPI_Comm comm, long count, hsize_t& first, hsize_t& total) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  long before = 0, all = 0;
  MPI_Exscan(&count, &before, 1, MPI_LONG, MPI_SUM, comm);
  if (rank == 0) before = 0;  // MPI_Exscan leaves rank 0's result undefined
  MPI_Allreduce(&count, &all, 1, MPI_LONG, MPI_SUM, comm);
  first = static_cast<hsize_t>(before);
  total = static_cast<hsize_t>(all);
}

/// One grid per body (as the serial writer, apps/xdmf_writer.cc), each with
/// its own node numbering: a body's owned nodes numbered after the lower
/// ranks' nodes of that body, copies given their owner's number by one
/// scatter. Collective.
std::vector<GridRows> grid_rows(MPI_Comm comm, const parallel::DistributedLevel& level) {
  const grid::Mesh& mesh = level.mesh;
  const int n_bodies = mesh.n_bodies(), npc = grid::nodes_per_cell(mesh.cell_type);
  std::vector<GridRows> grids(n_bodies);
  auto body_of_node = [&](int v) { return n_bodies > 1 ? mesh.node_body[v] : 0; };
  auto body_of_cell = [&](int c) { return n_bodies > 1 ? mesh.cell_body[c] : 0; };
  for (int v = 0; v < level.n_owned_nodes; ++v) grids[body_of_node(v)].nodes.push_back(v);
  for (int c = 0; c < level.n_owned_cells; ++c) grids[body_of_cell(c)].cells.push_back(c);
  for (GridRows& g : grids) {
    hsize_t total = 0;
    prefix_sum(comm, static_cast<long>(g.nodes.size()), g.first_node, total);
    g.n_nodes = total;
    prefix_sum(comm, static_cast<long>(g.cells.size()), g.first_cell, total);
    g.n_cells = total;
  }
  // The grid number of every local node: the global node number without
  // bodies, else the owner's number in its body's grid.
  std::vector<double> number(mesh.n_nodes());
  if (n_bodies == 1) {
    for (int v = 0; v < mesh.n_nodes(); ++v) number[v] = static_cast<double>(level.node_global[v]);
  } else {
    parallel::Handle<Vec> owned;
    CMG_PETSC_CALL(VecCreateMPI(comm, level.n_owned_nodes, static_cast<PetscInt>(level.n_global_nodes), owned.out()));
    PetscScalar* a = nullptr;
    CMG_PETSC_CALL(VecGetArray(owned, &a));
    for (const GridRows& g : grids)
      for (std::size_t i = 0; i < g.nodes.size(); ++i) a[g.nodes[i]] = static_cast<double>(g.first_node + i);
    CMG_PETSC_CALL(VecRestoreArray(owned, &a));
    const solver::Vector all = parallel::local_values(level, 1, owned);
    for (int v = 0; v < mesh.n_nodes(); ++v) number[v] = all[v];
  }
  for (GridRows& g : grids)
    for (int c : g.cells)
      for (int k = 0; k < npc; ++k) g.topology.push_back(std::llround(number[mesh.cell_node(c, k)]));
  return grids;
}

}  // namespace

void write_distributed_xdmf(MPI_Comm comm, const std::string& directory, const std::string& name,
                            const parallel::DistributedLevel& level, const std::vector<Field>& fields,
                            const OutputMark& mark) {
  namespace fs = std::filesystem;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const grid::Mesh& mesh = level.mesh;
  const int npc = grid::nodes_per_cell(mesh.cell_type);
  for (const Field& f : fields) xdmf::check_field_size(f, mesh);  // sized for the local mesh
  // One grid without bodies; with bodies one per body under /bodies/b, each
  // numbered on its own (the serial layout, apps/xdmf_writer.cc).
  const std::vector<GridRows> grids = grid_rows(comm, level);
  const bool split = grids.size() > 1;

  const std::string h5_name = name + ".h5";
  const fs::path h5_path = fs::path(directory) / h5_name;
  const std::string status = mark.converged ? "converged" : "not converged";
  {
    ParallelH5File file(comm, h5_path.string());
    file.attribute("run_id", mark.run_id);
    file.attribute("status", status);
    for (std::size_t b = 0; b < grids.size(); ++b) {
      const GridRows& g = grids[b];
      const std::string prefix = split ? fmt::format("/bodies/{}", b) : std::string();
      std::vector<double> xyz;
      for (int v : g.nodes) xyz.insert(xyz.end(), mesh.nodes[v].begin(), mesh.nodes[v].end());
      file.write(prefix + "/mesh/geometry", xyz.data(), g.first_node, g.nodes.size(), g.n_nodes, 3, H5T_NATIVE_DOUBLE);
      file.write(prefix + "/mesh/topology", g.topology.data(), g.first_cell, g.cells.size(), g.n_cells, npc,
                 H5T_NATIVE_LLONG);
      for (const Field& f : fields) {
        const bool node = f.center == Field::Center::node;
        std::vector<double> values;
        for (int e : node ? g.nodes : g.cells)
          values.insert(values.end(), f.values.begin() + static_cast<long>(e) * f.components,
                        f.values.begin() + static_cast<long>(e + 1) * f.components);
        file.write(prefix + "/fields/" + f.name, values.data(), node ? g.first_node : g.first_cell,
                   node ? g.nodes.size() : g.cells.size(), node ? g.n_nodes : g.n_cells, f.components,
                   H5T_NATIVE_DOUBLE);
      }
    }
    file.close();
  }

  bool written = true;
  std::string error;
  if (rank == 0) {
    const std::string suffix = mark.converged ? "" : " (NOT CONVERGED)";
    std::string x = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
    x += xdmf::information(mark.run_id, status);
    if (split)
      x += fmt::format("  <Grid Name=\"{}{}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n", name, suffix);
    for (std::size_t b = 0; b < grids.size(); ++b) {
      const GridRows& g = grids[b];
      const std::string prefix = split ? fmt::format("/bodies/{}", b) : std::string();
      const std::string indent = split ? "  " : "";
      x += fmt::format("{}  <Grid Name=\"{}{}\" GridType=\"Uniform\">\n", indent, split ? mesh.bodies[b].name : name,
                       suffix);
      x += xdmf::topology(indent, xdmf::topology_name(mesh.cell_type), g.n_cells, npc, h5_name,
                          prefix + "/mesh/topology", 8);
      x += xdmf::geometry(indent, g.n_nodes, h5_name, prefix + "/mesh/geometry");
      for (const Field& f : fields) {
        const bool node = f.center == Field::Center::node;
        x += xdmf::attribute(indent, f, node ? g.n_nodes : g.n_cells, h5_name, prefix + "/fields/" + f.name);
      }
      x += indent + "  </Grid>\n";
    }
    if (split) x += "  </Grid>\n";
    x += " </Domain>\n</Xdmf>\n";
    try {
      xdmf::write_text(fs::path(directory) / (name + ".xdmf"), x);
    } catch (const std::exception& e) {
      written = false;
      error = e.what();
    }
  }
  int ok = written ? 1 : 0;
  MPI_Bcast(&ok, 1, MPI_INT, 0, comm);
  if (!ok) throw std::runtime_error(rank == 0 ? error : "rank 0 could not write the XDMF file");
}

}  // namespace cmg::apps::mpi
