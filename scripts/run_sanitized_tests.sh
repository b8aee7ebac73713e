#!/usr/bin/env bash
# Build ContactMG with AddressSanitizer + UBSan into build-asan/ and run the
# whole CTest suite; any sanitizer report fails its test (and a child process
# of `contactmg compare` / `bench` exits non-zero on one, failing its parent).
# One line for CI:  scripts/run_sanitized_tests.sh
# Extra arguments go to the cmake configure step.
#   CONTACTMG_ASAN_BUILD_DIR  build directory (default build-asan)
#   CONTACTMG_ASAN_FLAGS      optimisation/debug flags (default -O1 -g1: cheap
#                             to compile, file:line in every stack)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=${CONTACTMG_ASAN_BUILD_DIR:-build-asan}
flags=${CONTACTMG_ASAN_FLAGS:--O1 -g1}

# The options reach every process the tests start (CTest, std::system of
# compare/bench and the gtest discovery at build time inherit the environment).
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:strict_init_order=1:check_initialization_order=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$root/scripts/lsan.supp:print_suppressions=0

launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONTACTMG_SANITIZE=ON \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$flags -DNDEBUG" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$flags -DNDEBUG" \
  "${launcher[@]}" "$@"
cmake --build "$build" -j "$(nproc)"
# Tests without a TIMEOUT property (the library examples): 4 x the 900 s of
# scripts/run_tests.sh; the others carry CONTACTMG_TEST_TIMEOUT_SCALE.
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 3600
