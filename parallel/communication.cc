#include "parallel/communication.hh"

#include <petsclog.h>

namespace cmg::parallel {

CommunicationCount CommunicationCount::now() {
  return {petsc_send_len + petsc_isend_len, petsc_send_ct + petsc_isend_ct, petsc_allreduce_ct};
}

CommunicationCount CommunicationCount::total(MPI_Comm comm) const {
  double in[2] = {bytes_sent, messages_sent}, out[2] = {0, 0}, r = reductions, r_max = 0;
  PMPI_Allreduce(in, out, 2, MPI_DOUBLE, MPI_SUM, comm);  // PMPI: not counted itself
  PMPI_Allreduce(&r, &r_max, 1, MPI_DOUBLE, MPI_MAX, comm);
  return {out[0], out[1], r_max};
}

}  // namespace cmg::parallel
