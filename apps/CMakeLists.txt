# The contactmg command line: parameter files, output, reports.
# contactmg_apps holds everything but the solution writer, which comes in
# two variants: contactmg_apps_hdf5 (XDMF/HDF5, serial libhdf5) for
# contactmg, contactmg_apps_nohdf5 (refuses output.write) for
# contactmg-petsc, which links PETSc and with it Open MPI's HDF5 — the two
# HDF5 libraries must never meet in one executable.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER APP_SOURCES EXCLUDE REGEX "(main|xdmf_writer|xdmf_writer_none)\\.cc$")
if(NOT APP_SOURCES)
  return()
endif()
add_library(contactmg_apps STATIC ${APP_SOURCES})
target_include_directories(contactmg_apps PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(contactmg_apps PUBLIC contactmg_contact toml11::toml11 fmt::fmt)
target_compile_definitions(contactmg_apps PRIVATE CONTACTMG_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts"
  CONTACTMG_DATA_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/data")
if(TARGET contactmg_petsc)
  target_compile_definitions(contactmg_apps PRIVATE CONTACTMG_HAVE_PETSC=1)
endif()

add_library(contactmg_apps_hdf5 STATIC xdmf_writer.cc)
target_link_libraries(contactmg_apps_hdf5 PUBLIC contactmg_apps ${HDF5_C_LIBRARIES})
target_include_directories(contactmg_apps_hdf5 PUBLIC ${HDF5_C_INCLUDE_DIRS})
add_executable(contactmg main.cc)
target_link_libraries(contactmg PRIVATE contactmg_apps contactmg_apps_hdf5 CLI11::CLI11)
install(TARGETS contactmg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# contactmg with the PETSc solvers (petsc-rsls, petsc-ssls): started by
# `contactmg compare` for them, found beside contactmg.
if(TARGET contactmg_petsc)
  add_library(contactmg_apps_nohdf5 STATIC xdmf_writer_none.cc)
  target_link_libraries(contactmg_apps_nohdf5 PUBLIC contactmg_apps)
  add_executable(contactmg-petsc main.cc)
  target_compile_definitions(contactmg-petsc PRIVATE CONTACTMG_WITH_PETSC=1)
  target_link_libraries(contactmg-petsc PRIVATE contactmg_apps contactmg_apps_nohdf5 contactmg_petsc CLI11::CLI11)
  install(TARGETS contactmg-petsc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  add_dependencies(contactmg contactmg-petsc)  # compare starts it
endif()

# Programs that use ContactMG as a library (no apps/ code): run by CTest.
add_subdirectory(examples)

# contactmg-mpi-bench: the parallel pipeline timed (only with PETSc; links
# contactmg::parallel and with it PETSc's HDF5, no apps/ library).
if(TARGET contactmg_parallel)
  add_executable(contactmg-mpi-bench parallel/mpi_bench.cc)
  target_link_libraries(contactmg-mpi-bench PRIVATE contactmg_parallel CLI11::CLI11 fmt::fmt)
  target_compile_definitions(contactmg-mpi-bench PRIVATE CONTACTMG_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()

# contactmg-mpi: `contactmg run` on a distributed hierarchy (the parts that
# run in parallel so far; apps/parallel/mpi_main.cc).
# Its solution file is written collectively through Open MPI's parallel
# libhdf5 (the one PETSc links; Debian: libhdf5-openmpi-dev).
if(TARGET contactmg_parallel)
  pkg_check_modules(HDF5_MPI REQUIRED IMPORTED_TARGET GLOBAL hdf5-openmpi)
  add_library(contactmg_apps_hdf5_mpi STATIC parallel/distributed_xdmf_writer.cc xdmf_writer_none.cc)
  target_link_libraries(contactmg_apps_hdf5_mpi PUBLIC contactmg_apps contactmg_parallel PkgConfig::HDF5_MPI)
  add_executable(contactmg-mpi parallel/mpi_main.cc parallel/mpi_level.cc parallel/mpi_pairs.cc)
  target_link_libraries(contactmg-mpi PRIVATE contactmg_apps contactmg_apps_hdf5_mpi contactmg_parallel CLI11::CLI11
    fmt::fmt)
  target_compile_definitions(contactmg-mpi PRIVATE CONTACTMG_DATA_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/data")
  install(TARGETS contactmg-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
