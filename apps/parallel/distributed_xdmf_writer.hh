// The solution file of a contactmg-mpi run: one HDF5 file written
// collectively by every rank (MPI-IO through Open MPI's parallel libhdf5,
// the one PETSc links) and one XDMF file from rank 0, laid out as the
// serial writer's (apps/xdmf_writer.hh: /mesh/geometry, /mesh/topology,
// /fields/<name>), so that ParaView opens either the same way.
//
// A mesh of several bodies gets one grid per body (/bodies/b/mesh/...,
// /bodies/b/fields/..., a spatial collection in the XDMF file), each
// numbered on its own, as the serial writer does.
//
// Each rank writes the rows of what it owns: its owned nodes (of each body)
// after the lower ranks' and its owned cells after theirs (prefix sums), the
// cells' nodes by their owners' numbers (one scatter for the copies; 64-bit:
// a run past 2³¹ nodes stays readable). Fields come as the serial
// post-processing computes them on the rank's local mesh (owned entities
// first, ghosts after, which are not written).
//
// Consistency under failure: the files go into the run folder of an
// OutputSet (apps/output_set.hh) that rank 0 publishes after the collective
// close, so a run that fails or is killed on any rank leaves the previous
// complete set visible and no new file under the stable names.
#pragma once

#include <mpi.h>

#include <string>
#include <vector>

#include "apps/xdmf_writer.hh"
#include "parallel/distributed_hierarchy.hh"

namespace cmg::apps::mpi {

/// Writes directory/name.h5 (collectively) and directory/name.xdmf (rank 0).
/// `fields` are sized for level.mesh. Collective; throws std::runtime_error
/// naming the file on every rank if writing fails on any.
void write_distributed_xdmf(MPI_Comm comm, const std::string& directory, const std::string& name,
                            const parallel::DistributedLevel& level, const std::vector<Field>& fields,
                            const OutputMark& mark);

}  // namespace cmg::apps::mpi
