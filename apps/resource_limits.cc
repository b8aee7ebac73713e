#include "apps/resource_limits.hh"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "apps/parameters.hh"

namespace cmg::apps {

namespace {

/// Per cell type on a uniformly refined mesh: nodes per cell (the limit of
/// refinement, from below) and matrix nonzeros per node row (the P1/Q1
/// stencil of an interior node, from below).
struct Stencil {
  double nodes_per_cell;
  double nonzeros_per_node;
  int refinement_factor;  // children per cell
};

Stencil stencil_of(grid::CellType type) {
  switch (type) {
    case grid::CellType::tri3:
      return {0.5, 7.0, 4};
    case grid::CellType::quad4:
      return {1.0, 9.0, 4};
    case grid::CellType::tet4:
      return {1.0 / 6.5, 14.0, 8};
    case grid::CellType::hex8:
      return {1.0, 27.0, 8};
  }
  return {0.5, 7.0, 4};
}

// What the run holds at least, per stored matrix entry and per node: the
// finest matrix twice (the assembled system and the one the solvers read,
// value and column index each: 2 × 12 bytes; measured peaks are 3–6 × one
// matrix, see the note) and the mesh and a handful of vectors.
constexpr double kBytesPerEntry = 2 * 12.0;
constexpr double kBytesPerNode = 8 * 8.0 + 3 * 8.0;

double bytes_of(const Stencil& s, double nodes, double cells, int block_size, int npc) {
  return nodes * s.nonzeros_per_node * block_size * block_size * kBytesPerEntry + nodes * kBytesPerNode +
         cells * npc * 4.0;
}

}  // namespace

std::size_t machine_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) : 0;
}

std::size_t default_memory_limit() {
  const std::size_t m = machine_memory_bytes();
  return m > 0 ? m / 4 * 3 : std::size_t{8} << 30;
}

std::size_t parse_memory_size(const std::string& text, const std::string& what) {
  std::size_t pos = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &pos);
  } catch (const std::exception&) {
    pos = 0;
  }
  std::string unit = text.substr(pos);
  std::transform(unit.begin(), unit.end(), unit.begin(), [](unsigned char c) { return std::tolower(c); });
  double scale = 0.0;
  if (unit.empty() || unit == "b") scale = 1.0;
  for (const auto& [u, s] :
       {std::pair{"k", 1024.0}, {"m", 1024.0 * 1024}, {"g", 1024.0 * 1024 * 1024}, {"t", 1024.0 * 1024 * 1024 * 1024}})
    if (unit == u || unit == std::string(u) + "b" || unit == std::string(u) + "ib") scale = s;
  const double bytes = value * scale;
  if (pos == 0 || scale == 0.0 || !(bytes >= 1.0) || bytes > 1e18)
    throw InputError(fmt::format("{} '{}': expected a memory size such as 16G, 800M or a number of bytes", what, text));
  return static_cast<std::size_t>(bytes);
}

SizeEstimate estimate_run_size(const grid::Mesh& coarse, int levels, int block_size) {
  const Stencil s = stencil_of(coarse.cell_type);
  SizeEstimate e;
  e.level = levels;
  e.cells = static_cast<double>(coarse.n_cells()) * std::pow(s.refinement_factor, levels);
  e.nodes = std::max(static_cast<double>(coarse.n_nodes()), e.cells * s.nodes_per_cell);
  e.dofs = e.nodes * block_size;
  e.bytes = bytes_of(s, e.nodes, e.cells, block_size, grid::nodes_per_cell(coarse.cell_type));
  return e;
}

long max_coarse_cells(std::size_t limit, int dim, int levels, int block_size) {
  // The element type is not known before meshing: the cheapest per cell.
  const Stencil s = stencil_of(dim == 2 ? grid::CellType::tri3 : grid::CellType::tet4);
  const double per_cell = bytes_of(s, s.nodes_per_cell, 1.0, block_size, dim + 1);
  const double cells = static_cast<double>(limit) / per_cell / std::pow(s.refinement_factor, levels);
  return static_cast<long>(std::clamp(cells, 1.0, static_cast<double>(std::numeric_limits<long>::max() / 2)));
}

void check_run_size(const SizeEstimate& e, std::size_t limit, const std::string& file) {
  if (e.bytes <= static_cast<double>(limit)) return;
  throw InputError(fmt::format(
      "{}: the run would need at least {} ({:.3g} cells, {:.3g} dofs on level {}), more than the memory limit {} "
      "(--max-memory, default 3/4 of the machine's memory); lower mesh.levels or coarsen the mesh",
      file, format_bytes(e.bytes), e.cells, e.dofs, e.level, format_bytes(static_cast<double>(limit))));
}

std::string format_bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 6) {
    bytes /= 1024.0;
    ++u;
  }
  return fmt::format("{:.3g} {}", bytes, units[u]);
}

}  // namespace cmg::apps
