// The solution file of a contactmg-mpi run: one HDF5 file written
// collectively by every rank (MPI-IO through Open MPI's parallel libhdf5,
// the one PETSc links) and one XDMF file from rank 0, laid out as the
// serial writer's (apps/xdmf_writer.hh: /mesh/geometry, /mesh/topology,
// /fields/<name>), so that ParaView opens either the same way.
//
// Each rank writes the rows of what it owns: its owned nodes at their
// global numbers (DistributedLevel::first_node ...), its owned cells after
// the cells of the lower ranks (prefix sums), their node numbers global
// (64-bit: a run past 2³¹ nodes stays readable). Fields come as the serial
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
