"""Shared pieces of the Python CAN checks (check_dbc.py, check_localize_log.py):
Debian's python-can and canmatrix (skip, exit 77, when missing), failure
collection, the DBC, and can-utils' log2asc."""
import os
import subprocess
import sys

try:
    import can  # noqa: F401  (re-exported for the checks)
    import canmatrix
    import canmatrix.formats
except ImportError as e:  # pragma: no cover
    print("SKIP: /usr/bin/python3 lacks python-can or canmatrix: %s" % e)
    sys.exit(77)

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)


def load_dbc(path):
    # canmatrix prints "xxx is not supported" for optional formats on import; harmless.
    db = canmatrix.formats.loadp_flat(path)
    check(db is not None, "DBC %s did not load" % path)
    return db


def decode(db, frame_id, data):
    """Physical values of one frame's signals, by name, decoded with the DBC."""
    frame = db.frame_by_id(canmatrix.ArbitrationId(frame_id))
    if frame is None:
        FAILURES.append("DBC has no frame 0x%X" % frame_id)
        return {}
    return {name: float(sig.phys_value) for name, sig in frame.decode(bytes(data)).items()}


def angle_diff_deg(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def check_log2asc(log_path, frames):
    """log2asc converts the candump log with exit 0, no complaint, and `frames` Rx lines."""
    out = log_path + ".asc"
    r = subprocess.run(["log2asc", "-I", log_path, "-O", out, "can0"], capture_output=True, text=True)
    check(r.returncode == 0, "log2asc %s: exit %d" % (log_path, r.returncode))
    check(r.stderr.strip() == "" and r.stdout.strip() == "",
          "log2asc %s complained: %r %r" % (log_path, r.stdout, r.stderr))
    text = open(out).read() if os.path.exists(out) else ""
    n = sum(1 for l in text.splitlines() if " Rx " in l)
    check(n == frames, "log2asc %s: %d frames in the ASC file, expected %d" % (log_path, n, frames))


def report(summary):
    """Prints the first failures and the summary; the exit status."""
    for f in FAILURES[:30]:
        print("FAIL:", f)
    print("%s, %d failures" % (summary, len(FAILURES)) if summary else "%d failures" % len(FAILURES))
    return 1 if FAILURES else 0
