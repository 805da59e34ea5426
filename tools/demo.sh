#!/usr/bin/env bash
# The README's demo command: installs the dependencies, builds reflo (Release)
# and runs `reflo demo` on the bundled default scenario.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"${REFLO_JOBS:-$(nproc)}" --target reflo
exec build/bin/reflo demo "$@"
