# contactmg::parallel -- the distributed grid hierarchy and the solvers of a
# parallel run (DESIGN.md, "Room for what comes next"): partitioning (METIS),
# ownership and numbering (MPI), distributed matrices, Galerkin products and
# the coarsest solve (PETSc). Built with PETSc only; it links PETSc and with
# it Open MPI's HDF5, so it never meets contactmg_apps_hdf5 in one program.
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
file(GLOB PARALLEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
file(GLOB PARALLEL_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hh)
contactmg_library(parallel SOURCES ${PARALLEL_SOURCES} HEADERS ${PARALLEL_HEADERS}
  PUBLIC_DEPS contactmg_contact contactmg_grid PkgConfig::PETSC MPI::MPI_C PRIVATE_DEPS fmt::fmt ${METIS_LIBRARY})
target_include_directories(contactmg_parallel PRIVATE ${METIS_INCLUDE_DIR})
# The C API only: Open MPI's mpi.h would otherwise pull in its deprecated C++
# bindings (libmpi_cxx), which nothing here links.
target_compile_definitions(contactmg_parallel PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
