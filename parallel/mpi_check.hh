// Error checks of MPI and PETSc calls: a failed call becomes an exception
// naming the call (MPI's default handler would abort without saying where).
#pragma once

#include <mpi.h>

#include <stdexcept>
#include <string>

namespace cmg::parallel {

inline void check_mpi(int status, const char* call) {
  if (status != MPI_SUCCESS)
    throw std::runtime_error(std::string(call) + " failed (MPI error " + std::to_string(status) + ")");
}

}  // namespace cmg::parallel
