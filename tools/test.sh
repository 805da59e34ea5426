#!/usr/bin/env bash
# The README's test command: installs the dependencies, builds reflo twice
# (Release with gcc, and clang with AddressSanitizer + UndefinedBehaviorSanitizer
# and the libFuzzer targets), runs the whole CTest suite in both, then every
# fuzz target for 15 s. Exits non-zero when anything fails.
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh

JOBS="${REFLO_JOBS:-$(nproc)}"
# Each stage's heading carries the time since the start (the whole should stay under 30 min on 2 cores).
stage() { echo "== $1 (at $((SECONDS / 60)) min $((SECONDS % 60)) s) =="; }
export CTEST_OUTPUT_ON_FAILURE=1
# Tests that compare against a real vcan0 or python modules skip clearly when absent.

stage "Release build"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$JOBS"
stage "Release tests"
(cd build && ctest -j"$JOBS" --timeout 900)

# One sanitizer build serves the suite and the fuzzers: clang with AddressSanitizer,
# UndefinedBehaviorSanitizer and libFuzzer's coverage (build-asan/). Two builds (gcc ASan
# for the suite, clang for the fuzzers) were 20 of the CI's 37 minutes.
if [ "${REFLO_SKIP_SANITIZERS:-0}" != "1" ]; then
  stage "ASan/UBSan build (clang, with the fuzz targets)"
  # -g1: line tables for the sanitizers' stack traces without full debug info.
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
    -DREFLO_SANITIZE=ON -DREFLO_FUZZ=ON -DREFLO_FUZZ_SECONDS=15 -DREFLO_BUILD_BENCHMARKS=OFF \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1"
  cmake --build build-asan -j"$JOBS"
  stage "ASan/UBSan tests"
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest -j"$JOBS" --timeout 1800 -LE fuzz)
  if [ "${REFLO_SKIP_FUZZ:-0}" != "1" ]; then
    # libFuzzer targets: every parser for 15 s from its seeds, one per core.
    stage "Fuzz targets (15 s each)"
    (cd build-asan && ctest -L fuzz -j"$JOBS" --output-on-failure)
  fi
fi
stage "done"
