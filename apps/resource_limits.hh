// Resource guards of `contactmg run` (reliability issue, class 11): the size
// of a run is estimated before the work that would exhaust the machine
// starts — from the domain and mesh.size before a .geo is meshed, from the
// coarse mesh and the level count before the refinement — and a run whose
// estimate exceeds the memory limit is refused with the estimate and the
// limit (exit 2) instead of dying of bad_alloc or swapping minutes later.
//
// The estimate is a lower bound of what the run needs (the finest level's
// matrix, mesh and hierarchy, from the cell count and the stencil of the
// element type), so that no run that fits is refused; a run that passes can
// still run out of memory, which then ends with a clear error too (main.cc).
#pragma once

#include <cstddef>
#include <string>

#include "grid/mesh.hh"

namespace cmg::apps {

/// Physical memory of the machine in bytes (0 if unknown).
std::size_t machine_memory_bytes();
/// The default limit: 3/4 of the physical memory (8 GiB if unknown).
std::size_t default_memory_limit();
/// "16G", "800M", "512K", "1.5G" (binary units, case-insensitive, optional
/// trailing B/iB) or a plain number of bytes. Throws InputError naming
/// `what` (the option) if the text is no positive size.
std::size_t parse_memory_size(const std::string& text, const std::string& what);

struct SizeEstimate {
  int level = 0;       ///< the finest level
  double cells = 0.0;  ///< on the finest level
  double nodes = 0.0;  ///< on the finest level
  double dofs = 0.0;   ///< nodes × block size
  double bytes = 0.0;  ///< lower bound of the run's memory
};

/// The finest level of `levels` uniform refinements of `coarse`.
SizeEstimate estimate_run_size(const grid::Mesh& coarse, int levels, int block_size);
/// The most cells a coarse mesh may have so that `levels` refinements stay
/// within `limit` (for grid::MeshReadOptions::max_cells).
long max_coarse_cells(std::size_t limit, int dim, int levels, int block_size);
/// Throws InputError (naming `file`, the estimate and the limit) if
/// estimate.bytes > limit.
void check_run_size(const SizeEstimate& estimate, std::size_t limit, const std::string& file);

/// "3.2 GiB", "512 MiB".
std::string format_bytes(double bytes);

}  // namespace cmg::apps
