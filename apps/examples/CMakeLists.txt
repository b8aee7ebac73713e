# Library examples: each solves a shipped problem through the installed
# headers only (contact::ContactProblem) and checks its result; CTest runs
# them, and tests/test_library_examples.cc compares them with `contactmg run`.
foreach(example signorini_one_body mortar_two_bodies)
  add_executable(example_${example} ${example}.cc)
  target_link_libraries(example_${example} PRIVATE contactmg_contact contactmg_grid)
  target_compile_definitions(example_${example} PRIVATE CONTACTMG_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  if(CONTACTMG_BUILD_TESTS)
    add_test(NAME example_${example} COMMAND example_${example})
  endif()
endforeach()
