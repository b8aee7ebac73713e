cmake_minimum_required(VERSION 3.20)
project(ContactMG VERSION 0.1.0 LANGUAGES C CXX)

# ContactMG: monotone multigrid for contact problems of elastic bodies.
# One library target per folder; dependencies point one way:
#   apps -> contact -> {transfer, solver, grid},  transfer -> grid.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "" FORCE)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(CONTACTMG_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(CONTACTMG_NATIVE "Compile with -march=native" OFF)
option(CONTACTMG_BUILD_TESTS "Build the tests" ON)
if(CONTACTMG_BUILD_TESTS)
  enable_testing()  # before the subdirectories: apps/examples registers tests too
endif()
# Every UBSan finding aborts (no recovery), so a test cannot pass over one.
# The libraries carry the flags as usage requirements: a program built against
# a sanitized ContactMG (also from an install prefix) is compiled and linked
# with them too; mixing instrumented and plain code of libstdc++'s annotated
# containers can report false container overflows. The optimisation and debug
# level come from the build type (scripts/run_sanitized_tests.sh: -O1 -g1).
set(CONTACTMG_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
if(CONTACTMG_SANITIZE)
  add_compile_options(${CONTACTMG_SANITIZE_FLAGS})
  add_link_options(-fsanitize=address,undefined)
endif()
if(CONTACTMG_NATIVE)
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SuiteSparse REQUIRED)      # cmake/FindSuiteSparse.cmake (Debian ships no config)
find_package(Gmsh REQUIRED)             # cmake/FindGmsh.cmake
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(toml11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(muparser REQUIRED)
find_package(fmt REQUIRED)
# PETSc (optional): the peers petsc-rsls, petsc-ssls of `contactmg compare`
# (petsc/, the executable contactmg-petsc). Without it the build is the same
# minus those; asking for them says that this build has no PETSc.
option(CONTACTMG_PETSC "Build the PETSc solvers (contactmg-petsc) when PETSc is found" ON)
if(CONTACTMG_PETSC AND NOT CONTACTMG_SANITIZE)
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(PETSC IMPORTED_TARGET PETSc)
  endif()
  if(PETSC_FOUND)  # Debian's PETSc.pc does not name MPI's headers
    find_package(MPI COMPONENTS C)
    if(NOT MPI_C_FOUND)
      set(PETSC_FOUND FALSE)
    endif()
  endif()
endif()

include(GNUInstallDirs)
set(CONTACTMG_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/contactmg)

# Headers are included as "solver/x.hh", "grid/x.hh", ... from the source
# root, and from include/contactmg after installation. HEADERS are the
# installed ones; a library's detail/ headers (included by its own sources
# and tests only) are not installed.
function(contactmg_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;HEADERS;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(contactmg_${name} ${ARG_SOURCES})
  add_library(contactmg::${name} ALIAS contactmg_${name})
  set_target_properties(contactmg_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME contactmg_${name})
  target_include_directories(contactmg_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CONTACTMG_INSTALL_INCLUDEDIR}>)
  target_link_libraries(contactmg_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_features(contactmg_${name} PUBLIC cxx_std_20)
  if(CONTACTMG_SANITIZE)
    target_compile_options(contactmg_${name} INTERFACE ${CONTACTMG_SANITIZE_FLAGS})
    target_link_options(contactmg_${name} INTERFACE -fsanitize=address,undefined)
  endif()
  # One export set per library, so that find_package(ContactMG COMPONENTS
  # solver) loads (and needs the dependencies of) that library alone.
  install(TARGETS contactmg_${name} EXPORT ContactMG-${name}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT ContactMG-${name} FILE ContactMG-${name}-targets.cmake NAMESPACE contactmg::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ContactMG)
  install(FILES ${ARG_HEADERS} DESTINATION ${CONTACTMG_INSTALL_INCLUDEDIR}/${name})
endfunction()

add_subdirectory(solver)
add_subdirectory(grid)
add_subdirectory(transfer)
add_subdirectory(contact)
if(PETSC_FOUND)
  add_subdirectory(petsc)
  add_subdirectory(parallel)
  message(STATUS "PETSc ${PETSC_VERSION}: building contactmg-petsc (petsc-rsls, petsc-ssls) and contactmg::parallel")
else()
  message(STATUS "PETSc not found: no contactmg-petsc (petsc-rsls, petsc-ssls)")
endif()
add_subdirectory(apps)

include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/ContactMGConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ContactMGConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ContactMG)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ContactMGConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ContactMGConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/ContactMGConfigVersion.cmake
  cmake/FindSuiteSparse.cmake cmake/FindGmsh.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ContactMG)

if(CONTACTMG_BUILD_TESTS)
  add_subdirectory(tests)
endif()
