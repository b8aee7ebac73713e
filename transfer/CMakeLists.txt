# contactmg::transfer -- mortar L2-projection between non-matching surfaces:
# contact search, projection, polygon clipping, segment integration, standard
# and dual multiplier bases, weighted gaps, averaged normals, basis change.
# CGAL (header-only) is a private dependency and is included by one source
# file only (detail/contact_search.cc); no public header
# includes it.
find_package(CGAL REQUIRED)
# detail/ holds what only this library's sources (and its tests) include:
# compiled, but its headers are not installed.
file(GLOB TRANSFER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cc)
file(GLOB TRANSFER_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hh)
contactmg_library(transfer SOURCES ${TRANSFER_SOURCES} HEADERS ${TRANSFER_HEADERS}
  PUBLIC_DEPS contactmg_grid Eigen3::Eigen PRIVATE_DEPS CGAL::CGAL)
