// The light half of the XDMF 3 output: the XML of a grid's topology,
// geometry and attributes pointing into an HDF5 file, shared by the serial
// writer (xdmf_writer.cc, serial libhdf5) and the collective one of
// contactmg-mpi (parallel/distributed_xdmf_writer.cc, Open MPI's libhdf5).
// No HDF5 here, so both can use it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "apps/xdmf_writer.hh"
#include "grid/mesh.hh"

namespace cmg::apps::xdmf {

/// XDMF's name of a cell type ("Triangle", "Tetrahedron", ...).
const char* topology_name(grid::CellType t);

/// <Topology> of n_cells cells of `per_cell` node numbers of `precision`
/// bytes (4: int, 8: 64-bit) in h5_name:dataset.
std::string topology(const std::string& indent, const char* type, std::size_t n_cells, int per_cell,
                     const std::string& h5_name, const std::string& dataset, int precision = 4);

/// <Geometry> of n_nodes points (x, y, z doubles).
std::string geometry(const std::string& indent, std::size_t n_nodes, const std::string& h5_name,
                     const std::string& dataset);

/// <Attribute> of field f over n entities.
std::string attribute(const std::string& indent, const Field& f, std::size_t n, const std::string& h5_name,
                      const std::string& dataset);

/// The run id and status as <Information> entries.
std::string information(const std::string& run_id, const std::string& status);

/// The number of a field's entities in `mesh`; throws std::logic_error for
/// a field of another size (a programming error).
std::size_t check_field_size(const Field& f, const grid::Mesh& mesh);

/// Writes `text` to `path`; throws std::runtime_error naming it on failure.
void write_text(const std::filesystem::path& path, const std::string& text);

}  // namespace cmg::apps::xdmf
