// Output of a solution on one mesh as HDF5 heavy data plus an XDMF 3 light
// file that ParaView (and VisIt) open directly: "Xdmf3ReaderS" in ParaView.
//
// A mesh with several bodies (grid/bodies.hh) becomes a spatial collection
// of one grid per body, named after it, each with its own copy of the nodes
// and fields (datasets /bodies/<index>/...); a mesh without bodies is one
// Uniform grid (datasets /mesh/..., /fields/...).
//
// One call writes a complete pair name.h5 / name.xdmf; the files are first
// written under temporary names and renamed at the end, so a failure never
// leaves a half-written pair behind.
#pragma once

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

/// Write mesh and fields to directory/name.h5 and directory/name.xdmf.
/// Throws std::runtime_error naming the file on any HDF5 failure.
void write_xdmf(const std::string& directory, const std::string& name, const grid::Mesh& mesh,
                const std::vector<Field>& fields);

}  // namespace cmg::apps
