// A string attribute of an HDF5 object, for both solution writers: the
// serial one (xdmf_writer.cc, serial libhdf5) and the collective one
// (parallel/distributed_xdmf_writer.cc, Open MPI's libhdf5, where every
// rank makes the same call). Inline, so each is compiled against its own
// hdf5.h: the two libraries never meet in one executable.
#pragma once

#include <hdf5.h>

#include <string>

namespace cmg::apps {

/// Writes `value` as the null-terminated string attribute `name` of `object`.
/// Returns false on any HDF5 failure.
inline bool write_string_attribute(hid_t object, const std::string& name, const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t status = attr >= 0 ? H5Awrite(attr, type, value.c_str()) : -1;
  if (attr >= 0) H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
  return status >= 0;
}

}  // namespace cmg::apps
