#!/usr/bin/env bash
# Build the libFuzzer harnesses of fuzz/ (clang-14, ASan + UBSan) into
# build-fuzz/ and fuzz each target for SECONDS (default 60) under nice,
# starting from its committed corpus fuzz/corpus/<target>/ (new inputs go to
# a scratch copy, the committed corpus is not changed). Fails on any finding
# (crash, sanitizer report, unexpected exception, timeout, > 2 GB memory);
# the input is kept in build-fuzz/findings/<target>/ (FUZZ_BUILD_DIR: another
# build directory).
#   scripts/run_fuzz.sh [SECONDS] [TARGET...]     (targets: see fuzz/CMakeLists.txt)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
build=${FUZZ_BUILD_DIR:-build-fuzz}
((${#targets[@]})) || targets=(parameters expression msh solution)

launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
CC=clang-14 CXX=clang++-14 cmake -S fuzz -B "$build" -G Ninja "${launcher[@]}" > /dev/null
nice -n 10 cmake --build "$build" -j "$(nproc)"

export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
failed=()
for t in "${targets[@]}"; do
  work=$build/corpus/$t findings=$build/findings/$t
  rm -rf "$work" "$findings"
  mkdir -p "$work" "$findings"
  cp fuzz/corpus/"$t"/* "$work"/
  args=(-max_total_time="$seconds" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1
    -artifact_prefix="$findings"/)
  if [ -f fuzz/"$t".dict ]; then args+=(-dict=fuzz/"$t".dict); fi
  log=$build/fuzz_$t.log
  if nice -n 15 "$build"/fuzz_"$t" "${args[@]}" "$work" > "$log" 2>&1; then
    echo "fuzz $t: ${seconds} s, $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$') runs," \
      "$(grep -E '^#[0-9]+' "$log" | tail -1 | grep -oE 'cov: [0-9]+ ft: [0-9]+'), no finding"
  else
    failed+=("$t")
    echo "fuzz $t: FINDING (log $log, input in $findings/):" >&2
    grep -E 'ERROR|SUMMARY|runtime error|unexpected exception|#[0-9]+ 0x.* in ' "$log" | head -20 >&2
    if grep -qE '#[0-2] 0x[0-9a-f]+ in .*libgmsh' "$log"; then
      echo "fuzz $t: the top of the stack is inside libgmsh: gmsh's own bug (third-party), see fuzz/README.md" >&2
    fi
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: findings in: ${failed[*]}" >&2
  exit 1
fi
