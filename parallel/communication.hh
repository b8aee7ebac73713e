// What a parallel run communicates, as PETSc counts it: the bytes and
// messages this rank sent (PETSc's logging wraps every MPI send it makes,
// the vector scatters of the matvecs, sweeps and transfers included) and the
// global reductions. A snapshot; differences of two give one phase's share.
#pragma once

#include <mpi.h>

namespace cmg::parallel {

struct CommunicationCount {
  double bytes_sent = 0.0, messages_sent = 0.0, reductions = 0.0;

  static CommunicationCount now();  ///< this rank's totals so far
  CommunicationCount operator-(const CommunicationCount& o) const {
    return {bytes_sent - o.bytes_sent, messages_sent - o.messages_sent, reductions - o.reductions};
  }
  /// Sum over the ranks of bytes and messages, max of the reductions (each
  /// rank takes part in every one). Collective.
  CommunicationCount total(MPI_Comm comm) const;
};

}  // namespace cmg::parallel
