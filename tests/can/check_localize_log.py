#!/usr/bin/python3
"""End to end: `reflo localize --can_log` on a simulated corridor run.

The run sends the quality frame too (--config). The candump log is read by
python-can, decoded with calib/reflo.dbc by canmatrix, and compared with the
pose CSV of the same run: status exact, x/y within half a millimetre, heading
within half of 0.01 deg, stamps within a microsecond, the quality frame's
Reason (named by the DBC's VAL_ table) equal to the CSV's reason column.
can-utils' log2asc converts the log with exit 0 and no error text, and
`reflo can-decode` reads it back into the same poses and reasons.

Exit 77 (CTest SKIP_RETURN_CODE) only when python-can or canmatrix is missing.
"""
import argparse
import csv
import math
import os
import subprocess
import sys

from can_checks import angle_diff_deg, can, canmatrix, check, check_log2asc, decode, load_dbc, report

IDS = [0x260, 0x245, 0x244, 0x250]  # SORLA's three, then the quality frame


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print("FAIL: %s exited %d\n%s%s" % (" ".join(cmd), r.returncode, r.stdout, r.stderr))
        sys.exit(1)
    return r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reflo", required=True)
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--scenario", default="corridor_1.4")
    ap.add_argument("--max_scans", default="40")
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    sim = os.path.join(a.workdir, "sim")
    poses = os.path.join(a.workdir, "poses.csv")
    log = os.path.join(a.workdir, "can.log")
    config = os.path.join(a.workdir, "quality.yaml")
    with open(config, "w") as f:
        f.write("can_extensions: {quality: true}\n")
    run([a.reflo, "simulate", "--scenario=" + a.scenario, "--out_dir=" + sim, "--max_scans=" + a.max_scans])
    cmd = [a.reflo, "localize", "--map=" + os.path.join(sim, "map.yaml"), "--scans=" + os.path.join(sim, "scans.log"),
           "--poses_out=" + poses, "--can_log=" + log, "--config=" + config]
    if os.path.exists(os.path.join(sim, "init_map.yaml")):
        cmd.append("--init_map=" + os.path.join(sim, "init_map.yaml"))
    if os.path.exists(os.path.join(sim, "mount.yaml")):
        cmd.append("--mount=" + os.path.join(sim, "mount.yaml"))
    run(cmd)

    rows = list(csv.DictReader(open(poses)))
    msgs = list(can.io.CanutilsLogReader(log))
    db = load_dbc(a.dbc)
    words = db.frame_by_id(canmatrix.ArbitrationId(0x250)).signal_by_name("Reason").values
    n = len(IDS)
    check(len(rows) > 0, "empty pose CSV")
    check("reason" in (rows[0] if rows else {}), "pose CSV has no reason column")
    check(len(msgs) == n * len(rows),
          "%d frames for %d poses (expected %d per scan)" % (len(msgs), len(rows), n))
    localized = 0
    for k, row in enumerate(rows):
        cycle = msgs[n * k:n * k + n]
        if len(cycle) < n:
            break
        ids = [m.arbitration_id for m in cycle]
        check(ids == IDS, "scan %d frame order %s" % (k, [hex(i) for i in ids]))
        if ids != IDS:
            continue
        stamp = float(row["stamp"])
        for m in cycle:
            check(abs(m.timestamp - stamp) <= 1.5e-6, "scan %d stamp %.6f vs CSV %.6f" % (k, m.timestamp, stamp))
            check(not m.is_extended_id and m.dlc == len(m.data), "scan %d frame kind" % k)
        d = [decode(db, m.arbitration_id, m.data) for m in cycle]
        status = int(row["status"])
        check(d[0]["NavStatus"] == status, "scan %d status %s vs %d" % (k, d[0]["NavStatus"], status))
        check(d[0]["DeviceId"] == 5 and d[0]["OutputMode"] == 1 and d[0]["Settings"] == 1, "scan %d status bytes" % k)
        # Reason: the DBC's word for the code, "none" for the CSV's empty cell.
        word = words.get(int(d[3]["Reason"]), "?")
        check(word == (row["reason"] or "none"), "scan %d Reason %s vs CSV '%s'" % (k, word, row["reason"]))
        check(d[3]["NavStatus"] == status, "scan %d quality NavStatus" % k)
        if status == 0:
            check(d[1]["X"] == 0 and d[1]["Y"] == 0 and d[2]["Theta"] == 0, "scan %d: status 0 with a pose" % k)
            continue
        if 1 <= status <= 3:
            localized += 1
        # Resolution 1 mm and 0.01 deg: half a step, plus the CSV's own rounding (1e-6 m, 1e-7 rad).
        check(abs(d[1]["X"] - float(row["x"])) <= 0.0005 + 1e-6, "scan %d X %s vs %s" % (k, d[1]["X"], row["x"]))
        check(abs(d[1]["Y"] - float(row["y"])) <= 0.0005 + 1e-6, "scan %d Y %s vs %s" % (k, d[1]["Y"], row["y"]))
        theta_deg = math.degrees(float(row["theta"]))
        check(angle_diff_deg(d[2]["Theta"], theta_deg) <= 0.005 + 1e-5,
              "scan %d Theta %s vs %s deg" % (k, d[2]["Theta"], theta_deg))
    check(localized > 0, "no localized scan in the run: the comparison would be empty")

    check_log2asc(log, len(msgs))

    back = os.path.join(a.workdir, "decoded.csv")
    run([a.reflo, "can-decode", log, "--poses_out=" + back])
    back_rows = list(csv.DictReader(open(back)))
    check(len(back_rows) == len(rows), "can-decode gave %d rows for %d" % (len(back_rows), len(rows)))
    for k, (b, row) in enumerate(zip(back_rows, rows)):
        check(b["stamp"] == row["stamp"], "can-decode row %d stamp %s vs %s" % (k, b["stamp"], row["stamp"]))
        check(b["status"] == row["status"], "can-decode row %d status" % k)
        check(b.get("reason") == row["reason"],
              "can-decode row %d reason %s vs %s" % (k, b.get("reason"), row["reason"]))
        if row["status"] != "0":
            check(abs(float(b["x"]) - float(row["x"])) <= 0.0005 + 1e-6, "can-decode row %d x" % k)
            check(abs(float(b["y"]) - float(row["y"])) <= 0.0005 + 1e-6, "can-decode row %d y" % k)

    return report("%d scans compared, %d localized" % (len(rows), localized))


if __name__ == "__main__":
    sys.exit(main())
