#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang, ASan + UBSan, in
# build-fuzz/, apart from the normal build) and runs each for SECONDS (default
# 60) through CTest, from its seeds in tests/fuzz/corpus/. Exits non-zero when
# a target finds a crash, a leak or a timeout; the input is left in build-fuzz/.
#   tools/fuzz.sh [SECONDS]         REFLO_FUZZ_FILTER=regex picks targets
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH="${1:-60}"
BUILD="${REFLO_FUZZ_BUILD_DIR:-build-fuzz}"
JOBS="${REFLO_JOBS:-$(nproc)}"
LAUNCHER=()
if command -v ccache > /dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ "${LAUNCHER[@]}" \
  -DREFLO_FUZZ=ON -DREFLO_BUILD_TESTS=OFF -DREFLO_BUILD_BENCHMARKS=OFF -DREFLO_FUZZ_SECONDS="$SECONDS_EACH" > /dev/null
cmake --build "$BUILD" -j"$JOBS" --target reflo_fuzzers
# ASan keeps every distinct allocation stack (30 frames by default) for its
# reports; fuzzed YAML keeps adding new ones, and a 43-minute run of
# fuzz_map_yaml fell to a quarter of a fresh process's rate (fuzz_config spent
# 35 % of its time in StackDepot::Put). With 4 frames the depot stays small;
# detection is unchanged, and a finding's reproducer can be run again with
# ASAN_OPTIONS unset for full stacks.
# A damaged bag's LZ4 or BZ2 header makes the decompressor allocate up to 4 MB
# per chunk. ASan hands the shadow of every freed large block back to the
# kernel (above 64 KB by default) and faults it in again on the next one;
# zeroing it in place instead cut 15,000 fuzz_bag runs from 70 s to 53-57 s.
# It changes how the shadow is cleared, not what is checked.
export ASAN_OPTIONS="${ASAN_OPTIONS:-malloc_context_size=4:clear_shadow_mmap_threshold=1000000000}"
# One fuzzer per core: each is a single process.
(cd "$BUILD" && ctest -L fuzz -R "${REFLO_FUZZ_FILTER:-.}" -j"$JOBS" --output-on-failure)
