#!/usr/bin/env bash
# The 72-hour soak in minutes (issue 14, section 3), two parts:
#
# replay: `reflo soak` drives 5,184,000 scans (72 h at 20 Hz) of a figure of
#   eight through the simulated warehouse, LiDAR only and with wheel odometry
#   (the two side by side, one per core), and tools/soak_plot.py draws
#   resident memory and mean error over simulated time.
# live: `reflo run` against `reflo fake-r2000` serving the same lap in a loop
#   at full speed (--rate=0) with 1 % packet drops and a disconnect every
#   300 s of scanner time (away 1 s of wall time, then new handles), for
#   1,000,000 scans. Every 100,000 scans delivered: the run process's resident
#   memory (VmRSS) and CPU time per scan. At the end: disconnects served by the
#   fake vs reconnects done by run, localized share, RSS growth after warm-up.
#
# Output in build/soak/: the rows (*.csv), the printed tables (*.txt), soak.svg;
# the live part's logs as live-*.log (SOAK_ROW_SCANS=N: a row every N scans). Exits non-zero when a part fails an
# acceptance check (replay: see cmd_soak.cc; live: resident memory grows by
# more than 1 MB after the first row, or a disconnect is not recovered from).
#   tools/soak.sh                  both parts, one after the other
#   tools/soak.sh replay [SCANS]   (tools/soak.sh SCANS: the same)
#   tools/soak.sh live [SCANS]
set -euo pipefail
cd "$(dirname "$0")/.."
MODE="${1:-all}"
if [[ "$MODE" =~ ^[0-9]+$ ]]; then
  set -- replay "$MODE"
  MODE=replay
fi
case "$MODE" in
  all | replay | live) ;;
  *) echo "usage: tools/soak.sh [replay|live] [SCANS]" >&2; exit 2 ;;
esac
OUT=build/soak
REFLO="${REFLO:-build/bin/reflo}"  # REFLO=PATH: another binary (e.g. a copy, while build/ is rebuilt)
if [ ! -x "$REFLO" ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
  cmake --build build -j"$(nproc)" --target reflo
fi
mkdir -p "$OUT"

replay() {
  local scans="$1" rc=0
  "$REFLO" soak --soak_scans="$scans" --soak_out="$OUT/lidar.csv" > "$OUT/lidar.txt" &
  local lidar=$!
  "$REFLO" soak --soak_scans="$scans" --soak_odometry --soak_out="$OUT/odometry.csv" > "$OUT/odometry.txt" &
  local odometry=$!
  wait "$lidar" || rc=1
  wait "$odometry" || rc=1
  tail -n 8 "$OUT/lidar.txt" "$OUT/odometry.txt"
  /usr/bin/python3 tools/soak_plot.py "$OUT/lidar.csv" "$OUT/odometry.csv" "$OUT/soak.svg"
  echo "soak: $OUT/soak.svg"
  return "$rc"
}

# Seconds since $1 (a date +%s.%N).
elapsed() { awk -v t0="$1" -v t1="$(date +%s.%N)" 'BEGIN { printf "%.1f", t1 - t0 }'; }

# The last "NAME N" in a line of counters.
counter() { grep -o "$2 [0-9]*" <<< "$1" | tail -n 1 | cut -d' ' -f2; }

live() {
  local scans="$1" row_scans="${SOAK_ROW_SCANS:-100000}" max_growth_kb=1024
  local faults="drop:0.01,disconnect_every:300:1"
  local sim="$OUT/live-sim" csv="$OUT/live.csv" txt="$OUT/live.txt"
  local fake_log="$OUT/live-fake.log" run_log="$OUT/live-run.log"
  # The scenario's map and mount (one scan of its log is enough).
  # (set -e does not hold in a function called with ||: each failure is checked.)
  "$REFLO" simulate --scenario=soak_eight --out_dir="$sim" --max_scans=1 > /dev/null || return 1
  "$REFLO" fake-r2000 --scenario=soak_eight --rate=0 --loop --port=0 --faults="$faults" \
    > "$OUT/live-fake.out" 2> "$fake_log" &
  FAKE_PID=$!
  local fake=$FAKE_PID
  trap 'kill "$FAKE_PID" 2> /dev/null || true' EXIT
  local port="" i
  for i in $(seq 100); do
    port=$(sed -n 's/^fake-r2000: listening on 127\.0\.0\.1:\([0-9]*\)$/\1/p' "$OUT/live-fake.out")
    [ -n "$port" ] && break
    sleep 0.1
  done
  if [ -z "$port" ]; then
    echo "soak live: the fake scanner did not start" >&2
    cat "$fake_log" >&2
    return 1
  fi
  local t0
  t0=$(date +%s.%N)
  "$REFLO" run --scanner="127.0.0.1:$port" --map="$sim/map.yaml" --mount="$sim/mount.yaml" \
    --max_scans="$scans" --stats_period_s=0.5 --state_file=none 2> "$run_log" &
  local run=$!
  # A row when a stats line first shows another 100,000 scans delivered: the
  # counters of that line, the process's VmRSS and CPU time (utime + stime).
  # A run that stops getting scans (a disconnect it does not recover from)
  # would never reach its count: stopped after 60 s without a new scan.
  local tick next=$row_scans line delivered rss cpu seen=-1 seen_at stalled=0
  tick=$(getconf CLK_TCK)
  seen_at=$(date +%s)
  echo "scans,wall_s,rss_kb,cpu_s,processed,localized,dropped_overload,handshakes" > "$csv"
  while kill -0 "$run" 2> /dev/null; do
    sleep 0.2
    line=$(tail -c 4096 "$run_log" | grep 'latency median' | tail -n 1 || true)
    [ -n "$line" ] || continue
    delivered=$(counter "$line" delivered)
    [ -n "$delivered" ] || continue
    if [ "$delivered" != "$seen" ]; then
      seen=$delivered
      seen_at=$(date +%s)
    elif [ $(( $(date +%s) - seen_at )) -gt 60 ]; then
      echo "soak live: no scan for 60 s after $delivered: stopping reflo run" >&2
      stalled=1
      kill -INT "$run"
    fi
    [ "$delivered" -ge "$next" ] || continue
    rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$run/status" 2> /dev/null) || continue
    cpu=$(awk -v t="$tick" '{printf "%.3f", ($14 + $15) / t}' "/proc/$run/stat" 2> /dev/null) || continue
    echo "$delivered,$(elapsed "$t0"),$rss,$cpu,$(counter "$line" processed),$(counter "$line" localized),$(counter "$line" overload),$(counter "$line" handshakes)" >> "$csv"
    next=$(( (delivered / row_scans + 1) * row_scans ))
  done
  local rc=0
  wait "$run" || rc=$?
  local wall
  wall=$(elapsed "$t0")
  kill -INT "$fake"
  wait "$fake" || true
  trap - EXIT
  local last served
  last=$(grep '^reflo run: ' "$run_log" | tail -n 1)
  served=$(grep '^fake-r2000: ' "$fake_log" | tail -n 1)
  /usr/bin/python3 - "$csv" "$scans" "$wall" "$max_growth_kb" "$rc" "$faults" "$last" "$served" "$stalled" \
    > "$txt" << 'EOF' || rc=1
import csv, re, statistics, sys
path, scans, wall, max_growth_kb, run_rc, faults, last, served, stalled = sys.argv[1:]
def counter(text, name):
    found = re.findall(r"\b" + name + r" (\d+)", text)
    return int(found[-1]) if found else None
rows = list(csv.DictReader(open(path)))
fails = []
print(f"reflo run against reflo fake-r2000 --scenario=soak_eight --rate=0 --loop --faults={faults}")
print("| scans delivered | wall (s) | RSS (MB) | CPU per delivered scan (us) | CPU per processed scan (us) | localized / processed |")
print("|---|---|---|---|---|---|")
per_scan = []
prev = {"scans": 0, "cpu_s": 0.0, "processed": 0}
for r in rows:
    d = int(r["scans"]) - int(prev["scans"])
    p = int(r["processed"]) - int(prev["processed"])
    c = float(r["cpu_s"]) - float(prev["cpu_s"])
    per_scan.append(1e6 * c / d)
    print(f"| {int(r['scans'])} | {float(r['wall_s']):.0f} | {int(r['rss_kb']) / 1024:.1f} | {1e6 * c / d:.1f} | "
          f"{1e6 * c / max(p, 1):.1f} | {100.0 * int(r['localized']) / max(int(r['processed']), 1):.2f} % |")
    prev = r
delivered, processed = counter(last, "delivered"), counter(last, "processed")
localized, overload = counter(last, "localized"), counter(last, "overload")
handshakes, run_disconnects = counter(last, "handshakes"), counter(last, "disconnects")
fake_disconnects = counter(served, "disconnects")
print(f"\n{delivered} scans delivered in {float(wall):.0f} s wall; processed {processed} "
      f"(dropped as overload, the newest scan won: {overload}), localized {localized} "
      f"({100.0 * localized / max(processed, 1):.2f} % of the processed)")
if len(rows) >= 2:
    growth = int(rows[-1]["rss_kb"]) - int(rows[0]["rss_kb"])
    print(f"  CPU per delivered scan, median of the rows after the first: {statistics.median(per_scan[1:]):.1f} us")
    ok = growth <= int(max_growth_kb)
    print(f"  resident memory {int(rows[0]['rss_kb'])} -> {int(rows[-1]['rss_kb'])} kB, after the warm-up (first row): "
          f"{growth:+d} kB (limit {max_growth_kb} kB): {'ok' if ok else 'FAILED'}")
    if not ok: fails.append("resident memory")
else:
    print("  fewer than 2 rows: resident memory growth not judged")
# Each disconnect the fake served must be followed by a handshake of run's,
# except the last when it came as run reached its count and stopped (run then
# has no reason to reconnect); a run that does not recover never reaches it.
reconnects = handshakes - 1
recovered = stalled == "0" and fake_disconnects in (reconnects, reconnects + 1)
late = " (the last as run stopped)" if fake_disconnects == reconnects + 1 else ""
print(f"  disconnects served by the fake {fake_disconnects}, seen by run {run_disconnects}, reconnects {reconnects}"
      f"{late}: {'ok' if recovered else 'FAILED'}")
if not recovered: fails.append("reconnects")
if int(run_rc) != 0:
    print(f"  reflo run exited with {run_rc}: FAILED")
    fails.append("exit code")
if delivered is None or delivered < int(scans):
    print(f"  fewer scans than asked ({delivered} < {scans}): FAILED")
    fails.append("scans")
print(f"  fake: {served}")
sys.exit(1 if fails else 0)
EOF
  cat "$txt"
  return "$rc"
}

rc=0
if [ "$MODE" = replay ] || [ "$MODE" = all ]; then
  replay "${2:-5184000}" || rc=1
fi
if [ "$MODE" = live ] || [ "$MODE" = all ]; then
  live "${2:-1000000}" || rc=1
fi
exit "$rc"
