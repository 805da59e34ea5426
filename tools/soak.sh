#!/usr/bin/env bash
# The 72-hour soak in minutes (replay part): `reflo soak` drives 5,184,000 scans
# (72 h at 20 Hz) of a figure of eight through the simulated warehouse, LiDAR
# only and with wheel odometry (the two side by side, one per core), and
# tools/soak_plot.py draws resident memory and mean error over simulated time.
# Output in build/soak/: the rows (*.csv), the printed tables (*.txt), soak.svg.
# Exits non-zero when a run fails an acceptance check (see cmd_soak.cc).
#   tools/soak.sh [SCANS]
set -euo pipefail
cd "$(dirname "$0")/.."
SCANS="${1:-5184000}"
OUT=build/soak
if [ ! -x build/bin/reflo ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
  cmake --build build -j"$(nproc)" --target reflo
fi
mkdir -p "$OUT"
build/bin/reflo soak --soak_scans="$SCANS" --soak_out="$OUT/lidar.csv" > "$OUT/lidar.txt" &
lidar=$!
build/bin/reflo soak --soak_scans="$SCANS" --soak_odometry --soak_out="$OUT/odometry.csv" > "$OUT/odometry.txt" &
odometry=$!
rc=0
wait "$lidar" || rc=1
wait "$odometry" || rc=1
tail -n 8 "$OUT/lidar.txt" "$OUT/odometry.txt"
/usr/bin/python3 tools/soak_plot.py "$OUT/lidar.csv" "$OUT/odometry.csv" "$OUT/soak.svg"
echo "soak: $OUT/soak.svg"
exit "$rc"
