// The solution writer of contactmg-petsc: none. PETSc links the Open MPI
// flavour of HDF5, and serial libhdf5 cannot be linked into the same
// executable, so this one writes no XDMF/HDF5; run_command refuses
// output.write = true before any work (xdmf_output_available()).
#include <stdexcept>

#include "apps/xdmf_writer.hh"

namespace cmg::apps {

bool xdmf_output_available() { return false; }

void write_xdmf(const std::string&, const std::string& name, const grid::Mesh&, const std::vector<Field>&,
                const OutputMark&) {
  throw std::runtime_error("this executable writes no XDMF/HDF5 output (" + name + ")");
}

}  // namespace cmg::apps
