# contactmg::grid -- meshes, gmsh input, refinement, hierarchy, elements, quadrature.
# detail/ holds what only this library's sources (and its tests) include:
# compiled, but its headers are not installed.
file(GLOB GRID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cc)
file(GLOB GRID_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hh)
contactmg_library(grid SOURCES ${GRID_SOURCES} HEADERS ${GRID_HEADERS}
  PUBLIC_DEPS Eigen3::Eigen PRIVATE_DEPS Gmsh::gmsh)
