#!/usr/bin/env python3
"""Grains and gap per angle ahead of the wire (where the wire is carried).

    scripts/front_grains.py [--from DEG] [--to DEG] [--bins N] RUN_DIR STEP [STEP ...]

For each STEP that has VTK output (output.vtk_every), one Markdown row: for N equal angle
bins from --from to --to degrees (default 54 to 126 in 10 bins of 7.2 degrees, the ten
front partitions around the apex at 90 degrees), seen from the wire's centre, the gap from
the wire's surface to the profile along the bin's middle ray and the number of grain
centres in the bin, as "gap : grains". The wire's centre and radius come from
vtk/wire_STEP.vtp (the mean of its points and their distance from it in x-y), the grains'
centres from vtk/grains_STEP.vtp (the mean of each grain's polygon corners, grain by its
`id` cell array), the profile from profile.csv (the rows of that step). Lengths in um, as
kerf writes them. With --csv, one CSV row a step and bin instead
(step,bin,from_deg,to_deg,gap_um,grains), for tables and plots. Only the standard
library, so it runs wherever kerf's outputs are.
"""
import argparse
import csv
import math
import pathlib
import sys
import xml.etree.ElementTree as ET
from collections import defaultdict


def read_vtp(path: pathlib.Path):
    """Points (x, y) and, per polygon, its point indices and its cell arrays."""
    piece = ET.parse(path).getroot().find("PolyData/Piece")
    flat = [float(v) for v in piece.find("Points/DataArray").text.split()]
    points = [(flat[i], flat[i + 1]) for i in range(0, len(flat), 3)]
    polys = {a.get("Name"): [int(v) for v in a.text.split()]
             for a in piece.findall("Polys/DataArray")}
    cells = {a.get("Name"): a.text.split() for a in piece.findall("CellData/DataArray")}
    start, corners = 0, []
    for end in polys.get("offsets", []):
        corners.append(polys["connectivity"][start:end])
        start = end
    return points, corners, cells


def ray_to_profile(profile, origin, theta):
    """Distance from origin along theta to the first crossing of the polyline (inf if none)."""
    dx, dy = math.cos(theta), math.sin(theta)
    best = math.inf
    for (ax, ay), (bx, by) in zip(profile, profile[1:]):
        ex, ey = bx - ax, by - ay
        wx, wy = ax - origin[0], ay - origin[1]
        den = dx * ey - dy * ex
        if abs(den) < 1e-15:
            continue
        t = (wx * ey - wy * ex) / den
        u = (wx * dy - wy * dx) / den
        if t > 0 and -1e-12 <= u <= 1 + 1e-12:
            best = min(best, t)
    return best


def profile_at(run: pathlib.Path, step: int):
    rows = defaultdict(list)
    with open(run / "profile.csv", newline="") as f:
        for r in csv.DictReader(f):
            rows[int(r["step"])].append((int(r["vertex"]), float(r["x_um"]), float(r["y_um"])))
    if step not in rows:
        raise SystemExit(f"front_grains: profile.csv of {run} has no step {step}")
    return [(x, y) for _, x, y in sorted(rows[step])]


def front_bins(run: pathlib.Path, step: int, lo: float, hi: float, bins: int):
    """(gap [um], grain centres) for each angle bin at STEP."""
    wpts, _, _ = read_vtp(run / "vtk" / f"wire_{step:05d}.vtp")
    cx = sum(p[0] for p in wpts) / len(wpts)
    cy = sum(p[1] for p in wpts) / len(wpts)
    rw = sum(math.hypot(p[0] - cx, p[1] - cy) for p in wpts) / len(wpts)
    gpts, corners, cells = read_vtp(run / "vtk" / f"grains_{step:05d}.vtp")
    sums = defaultdict(lambda: [0.0, 0.0, 0])
    for poly, gid in zip(corners, cells["id"]):
        s = sums[gid]
        for k in poly:
            s[0] += gpts[k][0]
            s[1] += gpts[k][1]
            s[2] += 1
    count = [0] * bins
    width = (hi - lo) / bins
    for sx, sy, n in sums.values():
        a = math.degrees(math.atan2(sy / n - cy, sx / n - cx))
        if lo <= a < hi:
            count[int((a - lo) // width)] += 1
    prof = profile_at(run, step)
    return [(ray_to_profile(prof, (cx, cy), math.radians(lo + (b + 0.5) * width)) - rw, count[b])
            for b in range(bins)]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", type=pathlib.Path)
    p.add_argument("steps", nargs="+", type=int)
    p.add_argument("--from", dest="lo", type=float, default=54.0, help="first bin's start [deg]")
    p.add_argument("--to", dest="hi", type=float, default=126.0, help="last bin's end [deg]")
    p.add_argument("--bins", type=int, default=10, help="equal angle bins")
    p.add_argument("--csv", action="store_true", help="CSV rows instead of a Markdown table")
    a = p.parse_args()
    if a.bins < 1 or not a.hi > a.lo:
        print("front_grains: need --bins >= 1 and --to > --from", file=sys.stderr)
        return 2
    width = (a.hi - a.lo) / a.bins
    if a.csv:
        print("step,bin,from_deg,to_deg,gap_um,grains")
    else:
        heads = [f"{a.lo + b * width:.0f}–{a.lo + (b + 1) * width:.0f}°" for b in range(a.bins)]
        print("| step | " + " | ".join(heads) + " |")
        print("|---" * (a.bins + 1) + "|")
    for s in a.steps:
        try:
            values = front_bins(a.run, s, a.lo, a.hi, a.bins)
        except FileNotFoundError as e:
            print(f"front_grains: {e.filename}: no such file (is step {s} a VTK step?)",
                  file=sys.stderr)
            return 1
        if a.csv:
            for b, (gap, n) in enumerate(values):
                print(f"{s},{b},{a.lo + b * width:.6g},{a.lo + (b + 1) * width:.6g},{gap:.4f},{n}")
        else:
            print(f"| {s} | " + " | ".join(f"{gap:.1f} : {n}" for gap, n in values) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
