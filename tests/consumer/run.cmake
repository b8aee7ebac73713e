# CTest driver: install the build tree into a scratch prefix, configure and
# build the consumer against it, run its programs.
#   -DVARIANT=full    find_package(ContactMG), all components
#   -DVARIANT=solver  find_package(ContactMG COMPONENTS solver) with every
#                     package other than Eigen and SuiteSparse hidden
#                     (CMAKE_DISABLE_FIND_PACKAGE_*); as a control, the same
#                     hiding must make a consumer of `contact` fail.
if(NOT VARIANT)
  set(VARIANT full)
endif()
set(prefix ${BIN}/consumer-${VARIANT}-prefix)
set(build ${BIN}/consumer-${VARIANT}-build)
file(REMOVE_RECURSE ${prefix} ${build} ${build}-control)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BIN} --prefix ${prefix} OUTPUT_QUIET RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "install failed")
endif()

# Internal headers stay out of the installation.
file(GLOB_RECURSE detail_dirs LIST_DIRECTORIES true ${prefix}/include/contactmg/*/detail)
if(detail_dirs)
  message(FATAL_ERROR "internal headers installed: ${detail_dirs}")
endif()

set(args -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
if(VARIANT STREQUAL "solver")
  foreach(p CGAL Gmsh HDF5 toml11 muparser fmt CLI11 GTest Boost)
    list(APPEND hidden -DCMAKE_DISABLE_FIND_PACKAGE_${p}=ON)
  endforeach()
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC} -B ${build}-control -G Ninja ${args} ${hidden}
    -DCONSUMER_COMPONENTS=contact OUTPUT_QUIET ERROR_QUIET RESULT_VARIABLE rc)
  if(NOT rc)
    message(FATAL_ERROR "control: a consumer of 'contact' configured with CGAL, gmsh, muparser, ... hidden")
  endif()
  list(APPEND args ${hidden} -DCONSUMER_COMPONENTS=solver)
  set(programs obstacle_fd)
else()
  set(programs obstacle_fd elastic_square)
endif()

execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC} -B ${build} -G Ninja ${args} RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer (${VARIANT}) failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${build} RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer (${VARIANT}) failed")
endif()
foreach(p IN LISTS programs)
  execute_process(COMMAND ${build}/${p} RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "the consumer program ${p} failed")
  endif()
endforeach()
