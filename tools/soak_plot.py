#!/usr/bin/python3
"""Plots `reflo soak` rows (--soak_out CSVs) as one SVG: resident memory and
mean position error over simulated hours, one line per run. No plotting
library: the SVG is written by hand, so that Debian's bare python3 runs it.

    tools/soak_plot.py LIDAR.csv ODOMETRY.csv OUT.svg
"""
import csv
import sys

W, H, M = 760, 260, 56  # panel width, height, margin (px)


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def panel(y0, title, unit, series, key):
    xs = [r["sim_hours"] for _, rs, _ in series for r in rs]
    ys = [r[key] for _, rs, _ in series for r in rs]
    x_max = max(xs) if xs else 1.0
    lo, hi = (min(ys), max(ys)) if ys else (0.0, 1.0)
    pad = max(0.05 * (hi - lo), 0.05 * abs(hi) + 1e-9)
    lo, hi = lo - pad, hi + pad
    px = lambda x: M + (W - 2 * M) * x / x_max
    py = lambda y: y0 + H - M + (-(H - 2 * M) * (y - lo) / (hi - lo))
    out = [f'<text x="{M}" y="{y0 + 24}" font-size="15">{title}</text>',
           f'<rect x="{M}" y="{y0 + M}" width="{W - 2 * M}" height="{H - 2 * M}" fill="none" stroke="#888"/>']
    for k in range(5):
        y = lo + (hi - lo) * k / 4
        out.append(f'<text x="{M - 6}" y="{py(y) + 4:.1f}" font-size="11" text-anchor="end">{y:.3g}</text>')
    for k in range(7):
        x = x_max * k / 6
        out.append(f'<text x="{px(x):.1f}" y="{y0 + H - M + 16}" font-size="11" text-anchor="middle">{x:.0f}</text>')
    out.append(f'<text x="{W / 2}" y="{y0 + H - 12}" font-size="12" text-anchor="middle">simulated hours</text>')
    out.append(f'<text x="14" y="{y0 + H / 2}" font-size="12" transform="rotate(-90 14 {y0 + H / 2})" '
               f'text-anchor="middle">{unit}</text>')
    for i, (label, rs, colour) in enumerate(series):
        pts = " ".join(f"{px(r['sim_hours']):.1f},{py(r[key]):.1f}" for r in rs)
        out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="1.5"/>')
        out.append(f'<text x="{W - M - 150}" y="{y0 + M + 16 + 16 * i}" font-size="12" fill="{colour}">{label}</text>')
    return out


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    series = [("LiDAR only", rows(sys.argv[1]), "#1f77b4"), ("with odometry", rows(sys.argv[2]), "#d62728")]
    body = panel(0, "Resident memory", "MB", series, "rss_mb")
    body += panel(H, "Mean position error per 100,000 scans", "mm", series, "mean_error_mm")
    with open(sys.argv[3], "w") as f:
        f.write(f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{2 * H}" '
                f'font-family="sans-serif">\n<rect width="100%" height="100%" fill="white"/>\n')
        f.write("\n".join(body) + "\n</svg>\n")


if __name__ == "__main__":
    main()
