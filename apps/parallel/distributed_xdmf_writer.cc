#include "apps/parallel/distributed_xdmf_writer.hh"

#include <fmt/format.h>
#include <hdf5.h>

#include <filesystem>
#include <stdexcept>

#include "apps/hdf5_attribute.hh"
#include "apps/xdmf_text.hh"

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

}  // namespace

void write_distributed_xdmf(MPI_Comm comm, const std::string& directory, const std::string& name,
                            const parallel::DistributedLevel& level, const std::vector<Field>& fields,
                            const OutputMark& mark) {
  namespace fs = std::filesystem;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const grid::Mesh& mesh = level.mesh;
  const int npc = grid::nodes_per_cell(mesh.cell_type);
  const hsize_t n_nodes = level.n_owned_nodes, n_cells = level.n_owned_cells;
  long first_cell = 0, owned_cells = level.n_owned_cells;
  MPI_Exscan(&owned_cells, &first_cell, 1, MPI_LONG, MPI_SUM, comm);
  if (rank == 0) first_cell = 0;                                  // MPI_Exscan leaves rank 0's result undefined
  for (const Field& f : fields) xdmf::check_field_size(f, mesh);  // sized for the local mesh

  const std::string h5_name = name + ".h5";
  const fs::path h5_path = fs::path(directory) / h5_name;
  const std::string status = mark.converged ? "converged" : "not converged";
  {
    ParallelH5File file(comm, h5_path.string());
    file.attribute("run_id", mark.run_id);
    file.attribute("status", status);
    file.write("/mesh/geometry", mesh.nodes.data()->data(), level.first_node, n_nodes, level.n_global_nodes, 3,
               H5T_NATIVE_DOUBLE);
    std::vector<long long> topology(n_cells * npc);
    for (std::size_t c = 0; c < n_cells; ++c)
      for (int k = 0; k < npc; ++k) topology[c * npc + k] = level.node_global[mesh.cell_node(static_cast<int>(c), k)];
    file.write("/mesh/topology", topology.data(), first_cell, n_cells, level.n_global_cells, npc, H5T_NATIVE_LLONG);
    for (const Field& f : fields) {
      const bool node = f.center == Field::Center::node;
      file.write("/fields/" + f.name, f.values.data(), node ? level.first_node : first_cell, node ? n_nodes : n_cells,
                 node ? level.n_global_nodes : level.n_global_cells, f.components, H5T_NATIVE_DOUBLE);
    }
    file.close();
  }

  bool written = true;
  std::string error;
  if (rank == 0) {
    const std::string suffix = mark.converged ? "" : " (NOT CONVERGED)";
    std::string x = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
    x += xdmf::information(mark.run_id, status);
    x += fmt::format("  <Grid Name=\"{}{}\" GridType=\"Uniform\">\n", name, suffix);
    x += xdmf::topology("", xdmf::topology_name(mesh.cell_type), level.n_global_cells, npc, h5_name, "/mesh/topology",
                        8);
    x += xdmf::geometry("", level.n_global_nodes, h5_name, "/mesh/geometry");
    for (const Field& f : fields) {
      const bool node = f.center == Field::Center::node;
      x += xdmf::attribute("", f, node ? level.n_global_nodes : level.n_global_cells, h5_name, "/fields/" + f.name);
    }
    x += "  </Grid>\n </Domain>\n</Xdmf>\n";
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
