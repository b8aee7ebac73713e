// libFuzzer harness: a .msh file read by load_mesh (grid/gmsh_reader.cc).
// gmsh (4.8, Debian's prebuilt, not instrumented) parses the bytes; what is
// ContactMG's code is everything after: the gmsh model turned into a Mesh
// (cell type, physical groups, node renumbering, facets), the orientation of
// the cells, validate_mesh and the outward orientation of the facets.
// A crash whose stack lies inside libgmsh is gmsh's, not ContactMG's: see
// fuzz/README.md. Accepted failure: std::runtime_error (load_mesh's errors).
#include <stdexcept>

#include "fuzz_input.hh"
#include "grid/gmsh_reader.hh"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = cmg::fuzz::scratch_file({reinterpret_cast<const char*>(data), size}, ".msh");
  cmg::fuzz::expect_clean<std::runtime_error>("msh", [&] {
    const cmg::grid::LoadedMesh m = cmg::grid::load_mesh(file);
    if (m.mesh.nodes.empty() || m.mesh.cells.empty()) throw std::logic_error("load_mesh: an empty mesh read");
  });
  return 0;
}
