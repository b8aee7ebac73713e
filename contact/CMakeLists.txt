# contactmg::contact -- mechanics: materials, assembly, boundary data, problems.
# CGAL (header-only) is a private dependency, included by surface_obstacle.cc
# only (STL reading, surface validation, AABB-tree distance queries); no
# public header includes it.
find_package(CGAL REQUIRED)
# detail/ holds what only this library's sources (and its tests) include:
# compiled, but its headers are not installed.
file(GLOB CONTACT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cc)
file(GLOB CONTACT_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hh)
if(NOT CONTACT_SOURCES)
  return()
endif()
contactmg_library(contact SOURCES ${CONTACT_SOURCES} HEADERS ${CONTACT_HEADERS}
  PUBLIC_DEPS contactmg_solver contactmg_grid contactmg_transfer PRIVATE_DEPS muparser::muparser fmt::fmt CGAL::CGAL)
