# contactmg::solver -- algebra only (Eigen + SuiteSparse), no meshes.
# detail/ holds what only this library's sources (and its tests) include:
# compiled, but its headers are not installed.
file(GLOB SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cc)
file(GLOB SOLVER_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hh)
contactmg_library(solver SOURCES ${SOLVER_SOURCES} HEADERS ${SOLVER_HEADERS}
  PUBLIC_DEPS Eigen3::Eigen SuiteSparse::cholmod)
