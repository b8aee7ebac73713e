# A user's own programs built against an installed ContactMG. With
# CONSUMER_COMPONENTS=solver only find_package(ContactMG COMPONENTS solver)
# is asked for (run.cmake then hides every other package: only Eigen and
# SuiteSparse may be needed); empty: all components.
cmake_minimum_required(VERSION 3.20)
project(ContactMGConsumer LANGUAGES CXX)
set(CONSUMER_COMPONENTS "" CACHE STRING "ContactMG components to ask for (empty: all)")
if(CONSUMER_COMPONENTS)
  find_package(ContactMG REQUIRED COMPONENTS ${CONSUMER_COMPONENTS})
else()
  find_package(ContactMG REQUIRED)
endif()

# The obstacle problem through the public headers of solver/ alone.
add_executable(obstacle_fd obstacle_fd.cc)
target_link_libraries(obstacle_fd PRIVATE contactmg::solver)

# Every installed header of every loaded component, included together in one
# file per component: what a library includes must have been installed.
foreach(c solver grid transfer contact)
  if(NOT TARGET contactmg::${c})
    continue()
  endif()
  get_target_property(inc contactmg::${c} INTERFACE_INCLUDE_DIRECTORIES)
  list(GET inc 0 inc)
  file(GLOB headers RELATIVE ${inc} ${inc}/${c}/*.hh)
  set(text "")
  foreach(h IN LISTS headers)
    string(APPEND text "#include \"${h}\"\n")
  endforeach()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/all_${c}_headers.cc "${text}")
  add_library(all_${c}_headers OBJECT ${CMAKE_CURRENT_BINARY_DIR}/all_${c}_headers.cc)
  target_link_libraries(all_${c}_headers PRIVATE contactmg::${c})
endforeach()

if(CONSUMER_COMPONENTS STREQUAL "solver")
  foreach(c grid transfer contact)
    if(TARGET contactmg::${c})
      message(FATAL_ERROR "COMPONENTS solver also loaded contactmg::${c}")
    endif()
  endforeach()
else()
  # Mesh, assembly and Hertz's formulas: grid + contact on top of solver.
  add_executable(elastic_square elastic_square.cc)
  target_link_libraries(elastic_square PRIVATE contactmg::contact)
endif()
