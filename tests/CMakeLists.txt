# One GoogleTest executable per component (tests/test_<component>.cc).
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
# test_petsc_vi links PETSc (Open MPI's HDF5) instead of the HDF5 writer: below.
list(FILTER TEST_SOURCES EXCLUDE REGEX "test_petsc_vi\\.cc$")
# The MPI tests (tests/mpi/) link PETSc and run under mpiexec: below.
set(TEST_LIBS contactmg::solver contactmg::grid contactmg::transfer)
if(TARGET contactmg_contact)
  list(APPEND TEST_LIBS contactmg::contact)
endif()
if(TARGET contactmg_apps)
  list(APPEND TEST_LIBS contactmg_apps contactmg_apps_hdf5)
endif()
# Sanitized builds run several times slower: CONTACTMG_TEST_TIMEOUT_SCALE
# multiplies every test's timeout (CTest 3.25 has no --timeout-multiplier).
if(CONTACTMG_SANITIZE)
  set(default_scale 4)
else()
  set(default_scale 1)
endif()
set(CONTACTMG_TEST_TIMEOUT_SCALE ${default_scale} CACHE STRING "Factor on the timeouts of the tests")
math(EXPR test_timeout "600 * ${CONTACTMG_TEST_TIMEOUT_SCALE}")
math(EXPR discovery_timeout "60 * ${CONTACTMG_TEST_TIMEOUT_SCALE}")
# One BLAS thread per test (as contactmg itself, apps/memory.hh):
# with ctest -j2 on two cores, idle OpenBLAS threads wait busily and slow
# every other test down.
set(test_environment "OPENBLAS_NUM_THREADS=1")
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${TEST_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CONTACTMG_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    CONTACTMG_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT ${discovery_timeout} PROPERTIES TIMEOUT ${test_timeout}
    ENVIRONMENT "${test_environment}")
endforeach()
# CGAL's exact kernel is the oracle of the polygon clipping test.
find_package(CGAL REQUIRED)
target_link_libraries(test_transfer_geometry PRIVATE CGAL::CGAL)

# find_package(ContactMG) from an install prefix, with consumer programs:
# all components, and the solver component alone (Eigen + SuiteSparse only).
add_test(NAME install_consumer COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DVARIANT=full
  -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
add_test(NAME install_consumer_solver COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DVARIANT=solver
  -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_consumer install_consumer_solver PROPERTIES TIMEOUT ${test_timeout} RUN_SERIAL TRUE)

# The library examples must exist before their comparison with `contactmg run`.
if(TARGET example_signorini_one_body)
  add_dependencies(test_library_examples example_signorini_one_body example_mortar_two_bodies)
endif()

# `contactmg run` killed (SIGKILL) at random moments and at every file
# operation on its output (strace fault injection) never leaves a mixed or
# partial set (apps/output_set.hh). Status 77: strace missing or not allowed.
find_package(Python3 COMPONENTS Interpreter)
if(TARGET contactmg AND Python3_Interpreter_FOUND)
  add_test(NAME output_kill COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/kill_output_test.py
    $<TARGET_FILE:contactmg> ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(output_kill PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  # A large-deformation run killed after a load step and restarted from its checkpoint.
  add_test(NAME restart_kill COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/restart_test.py
    $<TARGET_FILE:contactmg> ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(restart_kill PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 ENVIRONMENT "${test_environment}")
endif()

# PETSc's VI Newton methods (only with PETSc): agreement with TNNMG, and
# `contactmg compare` starting contactmg-petsc for them.
if(TARGET contactmg_petsc)
  add_executable(test_petsc_vi test_petsc_vi.cc)
  target_link_libraries(test_petsc_vi PRIVATE contactmg_apps contactmg_apps_nohdf5 contactmg_petsc GTest::gtest_main)
  target_compile_definitions(test_petsc_vi PRIVATE CONTACTMG_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  gtest_discover_tests(test_petsc_vi DISCOVERY_TIMEOUT ${discovery_timeout} PROPERTIES TIMEOUT ${test_timeout}
    ENVIRONMENT "${test_environment}")
  add_test(NAME petsc_compare COMMAND $<TARGET_FILE:contactmg> compare ${PROJECT_SOURCE_DIR}/data/membrane_obstacle.toml
    --solvers tnnmg,petsc-rsls --levels 2:4 --output ${PROJECT_BINARY_DIR}/petsc_compare)
  set_tests_properties(petsc_compare PROPERTIES TIMEOUT ${test_timeout})
endif()

# The parallel run (contactmg::parallel, only with PETSc): one MPI program,
# run on 1, 2 and 4 ranks (oversubscribed on a 2-core machine; Open MPI's
# environment switches also let root run it, as CI does).
find_package(MPI COMPONENTS C)
if(TARGET contactmg_parallel AND MPIEXEC_EXECUTABLE)
  file(GLOB MPI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_*.cc)
  add_executable(test_parallel mpi/mpi_test_main.cc ${MPI_TEST_SOURCES})
  target_link_libraries(test_parallel PRIVATE contactmg_parallel GTest::gtest)
  target_include_directories(test_parallel PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_parallel PRIVATE CONTACTMG_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  foreach(np 1 2 4)
    add_test(NAME parallel_np${np} COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_parallel>)
    set_tests_properties(parallel_np${np} PROPERTIES TIMEOUT ${test_timeout} PROCESSORS ${np}
      ENVIRONMENT "${test_environment};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  endforeach()
  # contactmg-mpi run against contactmg run on shipped parameter files
  # (reports, and the solution files by compare_solution_files).
  if(TARGET contactmg AND TARGET contactmg-mpi AND Python3_Interpreter_FOUND)
    add_executable(compare_solution_files mpi/compare_solution_files.cc)
    target_link_libraries(compare_solution_files PRIVATE PkgConfig::HDF5_MPI MPI::MPI_C)
    add_test(NAME parallel_run_against_serial COMMAND ${Python3_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_against_serial.py $<TARGET_FILE:contactmg> $<TARGET_FILE:contactmg-mpi>
      ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR}/data $<TARGET_FILE:compare_solution_files>)
    set_tests_properties(parallel_run_against_serial PROPERTIES TIMEOUT ${test_timeout} PROCESSORS 2)
    # A rank killed mid-run ends the whole run: non-zero, the rank named, no report.
    add_test(NAME parallel_kill_rank COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/kill_rank_test.py
      $<TARGET_FILE:contactmg-mpi> ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR}/data)
    set_tests_properties(parallel_kill_rank PROPERTIES TIMEOUT 300 PROCESSORS 2)
  endif()
endif()
