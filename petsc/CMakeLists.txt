# contactmg_petsc -- PETSc's SNESVINEWTONRSLS/SSLS as solver::BoxSolvers.
# Depends on contactmg_solver only (no meshes). Linked by contactmg-petsc
# alone: PETSc brings Open MPI's HDF5, contactmg links the serial one.
add_library(contactmg_petsc STATIC petsc_vi.cc)
target_include_directories(contactmg_petsc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(contactmg_petsc PUBLIC contactmg_solver PRIVATE PkgConfig::PETSC MPI::MPI_C)
