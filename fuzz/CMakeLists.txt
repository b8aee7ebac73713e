# libFuzzer harnesses of ContactMG's input readers (scripts/run_fuzz.sh).
# A project of its own: it compiles only the sources the readers need, with
# clang and -fsanitize=fuzzer,address,undefined, instead of the whole library.
#   CC=clang-14 CXX=clang++-14 cmake -S fuzz -B build-fuzz -G Ninja
cmake_minimum_required(VERSION 3.20)
project(ContactMGFuzz LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz harnesses need clang (libFuzzer): CXX=clang++-14")
endif()
set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
list(APPEND CMAKE_MODULE_PATH ${ROOT}/cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Gmsh REQUIRED)
find_package(toml11 REQUIRED)
find_package(muparser REQUIRED)
find_package(fmt REQUIRED)

set(SAN -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(-O1 -g ${SAN})
add_link_options(-fsanitize=address,undefined)

# The library code under test, instrumented (coverage + sanitizers).
file(GLOB GRID_SOURCES ${ROOT}/grid/*.cc)
add_library(lib_grid STATIC ${GRID_SOURCES})
target_include_directories(lib_grid PUBLIC ${ROOT})
target_link_libraries(lib_grid PUBLIC Eigen3::Eigen Gmsh::gmsh)

add_library(lib_expression STATIC ${ROOT}/contact/expression.cc)
target_include_directories(lib_expression PUBLIC ${ROOT})
target_link_libraries(lib_expression PUBLIC muparser::muparser)

add_library(lib_apps STATIC ${ROOT}/apps/parameters.cc ${ROOT}/apps/run_config.cc ${ROOT}/apps/json.cc
                             ${ROOT}/apps/solution_file.cc ${ROOT}/apps/output_paths.cc
                             ${ROOT}/contact/rigid_motion.cc)
target_include_directories(lib_apps PUBLIC ${ROOT})
target_link_libraries(lib_apps PUBLIC lib_expression lib_grid toml11::toml11 fmt::fmt)

foreach(target parameters expression msh solution)
  add_executable(fuzz_${target} fuzz_${target}.cc)
  target_link_libraries(fuzz_${target} PRIVATE lib_apps)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
