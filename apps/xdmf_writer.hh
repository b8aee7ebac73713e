// Output of a solution on one mesh as HDF5 heavy data plus an XDMF 3 light
// file that ParaView (and VisIt) open directly: "Xdmf3ReaderS" in ParaView.
//
// A mesh with several bodies (grid/bodies.hh) becomes a spatial collection
// of one grid per body, named after it, each with its own copy of the nodes
// and fields (datasets /bodies/<index>/...); a mesh without bodies is one
// Uniform grid (datasets /mesh/..., /fields/...).
//
// Both files carry the run id and the status of the run ("converged" or
// "not converged": HDF5 root attributes `run_id`, `status`; XDMF
// <Information> entries, and the grid names of a non-converged run end in
// "(NOT CONVERGED)", visible in ParaView's pipeline browser). The files are
// written in place: consistency under failure comes from the run folder of
// apps/output_set.hh they are written into.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "grid/mesh.hh"

namespace cmg::apps {

struct Field {
  enum class Center { node, cell } center = Center::node;
  std::string name;
  int components = 1;          ///< 1 scalar, 3 vector, 6 symmetric tensor (xx,yy,zz,yz,xz,xy)
  std::vector<double> values;  ///< entity-major: values[entity * components + c]
};

/// What the files say about the run that wrote them.
struct OutputMark {
  std::string run_id;
  bool converged = true;  ///< false: the fields are not a result (stopped solver, NaN)
};

/// Whether this executable writes XDMF/HDF5 (contactmg: yes; contactmg-petsc,
/// which links PETSc and with it Open MPI's HDF5, links
/// xdmf_writer_none.cc instead: serial and MPI HDF5 cannot share a process).
bool xdmf_output_available();

/// Write mesh and fields to directory/name.h5 and directory/name.xdmf.
/// Throws std::runtime_error naming the file on any HDF5 failure.
void write_xdmf(const std::string& directory, const std::string& name, const grid::Mesh& mesh,
                const std::vector<Field>& fields, const OutputMark& mark);

/// A rigid surface drawn beside the body (a moving .stl obstacle): its
/// triangles, and per step the moved vertices.
struct SurfaceMesh {
  std::vector<std::array<int, 3>> triangles;
  std::string name = "obstacle";
};

/// A temporal collection (one grid per load step) of one mesh: the heavy
/// data in directory/name.h5 (/mesh/... once, /steps/<k>/fields/<field>,
/// /steps/<k>/surface/geometry), the light data in directory/name.xdmf,
/// rewritten after every step, so that it lists exactly the steps written
/// so far (the file of a run that stops early holds its completed steps).
/// With a surface, each step is a spatial collection of the body and the
/// surface. Bodies (grid/bodies.hh) are not split here: one grid for the
/// whole mesh. Throws std::runtime_error naming the file on any failure.
class XdmfTimeSeries {
 public:
  XdmfTimeSeries(const std::string& directory, const std::string& name, const grid::Mesh& mesh,
                 const std::string& run_id, const SurfaceMesh* surface = nullptr);
  ~XdmfTimeSeries();
  XdmfTimeSeries(const XdmfTimeSeries&) = delete;
  XdmfTimeSeries& operator=(const XdmfTimeSeries&) = delete;

  /// One step at time `time` (the load parameter); `surface_points` are the
  /// surface's vertices at that time (required iff a surface was given).
  void add_step(double time, const std::vector<Field>& fields, const std::vector<grid::Point>& surface_points = {});
  /// Writes the status (the files' marks, as write_xdmf) and closes the .h5.
  void finish(bool converged);
  int n_steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cmg::apps
