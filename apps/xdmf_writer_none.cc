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

struct XdmfTimeSeries::Impl {};

XdmfTimeSeries::XdmfTimeSeries(const std::string&, const std::string& name, const grid::Mesh&, const std::string&,
                               const SurfaceMesh*) {
  throw std::runtime_error("this executable writes no XDMF/HDF5 output (" + name + ")");
}
XdmfTimeSeries::~XdmfTimeSeries() = default;
void XdmfTimeSeries::add_step(double, const std::vector<Field>&, const std::vector<grid::Point>&) {}
void XdmfTimeSeries::finish(bool) {}
int XdmfTimeSeries::n_steps() const { return 0; }

}  // namespace cmg::apps
