# The contactmg command line: parameter files, output, reports.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER APP_SOURCES EXCLUDE REGEX "main\\.cc$")
if(NOT APP_SOURCES)
  return()
endif()
add_library(contactmg_apps STATIC ${APP_SOURCES})
target_include_directories(contactmg_apps PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(contactmg_apps PUBLIC contactmg_contact toml11::toml11 fmt::fmt
  ${HDF5_C_LIBRARIES})
target_include_directories(contactmg_apps PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(contactmg_apps PRIVATE CONTACTMG_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts"
  CONTACTMG_DATA_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/data")
add_executable(contactmg main.cc)
target_link_libraries(contactmg PRIVATE contactmg_apps CLI11::CLI11)
install(TARGETS contactmg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Programs that use ContactMG as a library (no apps/ code): run by CTest.
add_subdirectory(examples)
