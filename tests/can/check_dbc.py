#!/usr/bin/python3
"""Checks calib/reflo.dbc against reflo's encoder and SORLA's real bytes.

1. The SORLA frames of CAN_data.txt, decoded with the DBC by canmatrix, give
   the values worked out by hand in sorla-can-protocol.md section 9.
2. A candump log with every reflo output frame (written by
   can_write_sample_logs), read by python-can and decoded with the DBC, gives
   the values that were encoded, within each signal's resolution.
3. The same for the input frames.
4. can-utils' log2asc converts both logs with exit 0 and no error text.
5. The quality frame's Reason VAL_ table names every FailReason code with the
   pose CSV's word (reasons.csv, from fail_reason.h; code 0 is "none").

Exit 77 (CTest SKIP_RETURN_CODE) only when python-can or canmatrix is missing.
"""
import argparse
import csv
import os
import subprocess
import sys

from can_checks import angle_diff_deg, can, canmatrix, check, check_log2asc, decode, load_dbc, report


def near(a, b, tol):
    return abs(a - b) <= tol


def angle_near(a_deg, b_deg, tol):
    return angle_diff_deg(a_deg, b_deg) <= tol


def check_sorla_capture(db, path):
    with open(path, "rb") as f:
        lines = [l.decode().strip() for l in f.read().split(b"\n")]
    lines = [l for l in lines if l]
    check(len(lines) == 4263, "CAN_data.txt: %d lines, expected 4263" % len(lines))
    # cycle: status, y mm, x mm, theta 0.01 deg (section 9)
    expected = {0: (2, -117, 5275, -302), 1: (2, -136, 5396, -300), 347: (3, -361, 23057, 9),
                600: (2, 62, 34657, 8531), 650: (2, 883, 34298, -16221), 1366: (4, 564, 1089, 17857)}
    for k, (status, y, x, theta) in expected.items():
        b = [[int(v) for v in lines[3 * k + i].split()] for i in range(3)]
        s = decode(db, 0x260, b[0])
        p = decode(db, 0x245, b[1])
        h = decode(db, 0x244, b[2])
        check(s.get("NavStatus") == status and s.get("DeviceId") == 5 and s.get("OutputMode") == 1
              and s.get("Settings") == 1, "cycle %d status via DBC: %s" % (k, s))
        check(near(p.get("Y", 1e9), y / 1000.0, 1e-9) and near(p.get("X", 1e9), x / 1000.0, 1e-9),
              "cycle %d position via DBC: %s, expected y %d x %d mm" % (k, p, y, x))
        check(near(h.get("Theta", 1e9), theta / 100.0, 1e-9), "cycle %d heading via DBC: %s" % (k, h))


def read_log(path):
    msgs = list(can.io.CanutilsLogReader(path))
    for m in msgs:
        check(not m.is_extended_id and not m.is_remote_frame, "unexpected frame kind in %s: %s" % (path, m))
    return msgs


def check_extensions(db, log_path, expected_path):
    msgs = read_log(log_path)
    rows = list(csv.DictReader(open(expected_path)))
    check(len(msgs) == 7 * len(rows), "%s: %d frames for %d cycles (expected 7 per cycle)" %
          (log_path, len(msgs), len(rows)))
    order = [0x260, 0x245, 0x244, 0x250, 0x251, 0x252, 0x253]
    for k, row in enumerate(rows):
        cycle = msgs[7 * k:7 * k + 7]
        if len(cycle) < 7:
            break
        ids = [m.arbitration_id for m in cycle]
        check(ids == order, "cycle %d frame order %s" % (k, [hex(i) for i in ids]))
        stamp = float(row["stamp"])
        for m in cycle:
            check(near(m.timestamp, stamp, 1.5e-6), "cycle %d stamp %.6f vs %.6f" % (k, m.timestamp, stamp))
        d = {m.arbitration_id: decode(db, m.arbitration_id, m.data) for m in cycle}
        status = int(row["status"])
        check(d[0x260]["NavStatus"] == status, "cycle %d NavStatus" % k)
        # Position 1 mm, heading 0.01 deg: half a step plus float noise.
        check(near(d[0x245]["X"], float(row["x"]), 0.0005 + 1e-6), "cycle %d X %s vs %s" % (k, d[0x245]["X"], row["x"]))
        check(near(d[0x245]["Y"], float(row["y"]), 0.0005 + 1e-6), "cycle %d Y" % k)
        check(angle_near(d[0x244]["Theta"], float(row["theta_deg"]), 0.005 + 1e-6),
              "cycle %d Theta %s vs %s" % (k, d[0x244]["Theta"], row["theta_deg"]))
        check(-180.0 < d[0x244]["Theta"] <= 180.0, "cycle %d Theta outside (-180, 180]" % k)
        q = d[0x250]
        check(near(q["Rms"], float(row["rms"]), 0.00005 + 1e-7), "cycle %d Rms %s vs %s" % (k, q["Rms"], row["rms"]))
        check(q["Matched"] == int(row["matched"]) and q["Detected"] == int(row["detected"]), "cycle %d counts" % k)
        check(q["NavStatus"] == status, "cycle %d quality NavStatus" % k)
        check(q["DetailPosePredicted"] == int(row["predicted"]), "cycle %d DetailPosePredicted %s" % (k, q))
        check(q["DetailPoseHeld"] == 0 and q["DetailValueClamped"] == 0, "cycle %d detail bits %s" % (k, q))
        check(q["DetailCovarianceValid"] == int(row["has_cov"]), "cycle %d DetailCovarianceValid" % k)
        check(cycle[3].dlc == 7, "cycle %d quality DLC %d, expected 7" % (k, cycle[3].dlc))
        check(q["Reason"] == int(row["reason"]), "cycle %d Reason %s vs %s" % (k, q["Reason"], row["reason"]))
        v = d[0x251]
        for name, col in (("Vx", "vx"), ("Vy", "vy"), ("Omega", "omega")):
            check(near(v[name], float(row[col]), 0.0005 + 1e-6), "cycle %d %s %s vs %s" % (k, name, v[name], row[col]))
        c = d[0x252]
        if int(row["has_cov"]):
            check(near(c["SigmaX"], float(row["sigma_x"]), 0.00005 + 1e-7), "cycle %d SigmaX" % k)
            check(near(c["SigmaY"], float(row["sigma_y"]), 0.00005 + 1e-7), "cycle %d SigmaY" % k)
            check(near(c["RhoXY"], float(row["rho"]), 0.00005 + 1e-6), "cycle %d RhoXY %s vs %s" % (k, c["RhoXY"], row["rho"]))
            check(near(c["SigmaTheta"], float(row["sigma_theta_deg"]), 0.0005 + 1e-6), "cycle %d SigmaTheta" % k)
        else:
            raw = bytes(cycle[5].data)
            check(raw[0:2] == b"\xff\xff" and raw[6:8] == b"\xff\xff", "cycle %d: covariance not marked n/a" % k)
        t = d[0x253]
        check(near(t["StampSeconds"] + t["StampMicroseconds"] * 1e-6, stamp, 1.5e-6), "cycle %d timestamp frame" % k)
        check(t["Counter"] == int(row["counter"]), "cycle %d Counter" % k)


def check_reasons(db, expected_path):
    rows = list(csv.DictReader(open(expected_path)))
    check(len(rows) == 12, "%s: %d reasons, expected 12" % (expected_path, len(rows)))
    expected = {int(r["code"]): (r["word"] or "none") for r in rows}
    frame = db.frame_by_id(canmatrix.ArbitrationId(0x250))
    sig = frame.signal_by_name("Reason") if frame is not None else None
    check(sig is not None, "DBC: no Reason signal in 0x250")
    if sig is None:
        return
    values = {int(k): v for k, v in sig.values.items()}
    check(values == expected, "DBC Reason VAL_ %s, fail_reason.h says %s" % (values, expected))
    check(int(sig.max) == max(expected), "DBC Reason range max %s, last code %d" % (sig.max, max(expected)))


def check_inputs(db, log_path, expected_path):
    msgs = read_log(log_path)
    rows = list(csv.DictReader(open(expected_path)))
    check(len(msgs) == len(rows), "%s: %d frames, expected %d" % (log_path, len(msgs), len(rows)))
    for m, row in zip(msgs, rows):
        check(m.arbitration_id == int(row["id"]), "input frame id 0x%X vs %s" % (m.arbitration_id, row["id"]))
        d = decode(db, m.arbitration_id, m.data)
        if m.arbitration_id == 0x258:
            check(near(d["X"], float(row["x"]), 0.0005 + 1e-6) and near(d["Y"], float(row["y"]), 0.0005 + 1e-6),
                  "SetPose %s vs %s" % (d, row))
            check(angle_near(d["Theta"], float(row["theta_deg"]), 0.005 + 1e-6), "SetPose Theta %s" % d)
        elif m.arbitration_id == 0x259:
            check(d["Command"] == 1, "Command %s" % d)
        else:
            check(near(d["V"], float(row["v"]), 0.5e-6 + 1e-9) and near(d["Omega"], float(row["omega"]), 0.5e-6 + 1e-9),
                  "Odometry %s vs %s" % (d, row))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--can_data", required=True)
    ap.add_argument("--writer", required=True, help="can_write_sample_logs executable")
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    db = load_dbc(a.dbc)
    check_sorla_capture(db, a.can_data)
    r = subprocess.run([a.writer, a.workdir], capture_output=True, text=True)
    if r.returncode != 0:
        print("FAIL: %s exited %d: %s" % (a.writer, r.returncode, r.stderr))
        return 1
    check_extensions(db, os.path.join(a.workdir, "ext.log"), os.path.join(a.workdir, "ext_expected.csv"))
    check_inputs(db, os.path.join(a.workdir, "inputs.log"), os.path.join(a.workdir, "inputs_expected.csv"))
    check_reasons(db, os.path.join(a.workdir, "reasons.csv"))
    for log in ("ext.log", "inputs.log"):
        path = os.path.join(a.workdir, log)
        check_log2asc(path, len(read_log(path)))
    return report("")


if __name__ == "__main__":
    sys.exit(main())
