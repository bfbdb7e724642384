#!/usr/bin/env python3
"""Markdown table of a kerf sweep: mean +- sample std over the seeds (sweep_mean.csv).

Usage: scripts/study_table.py SWEEP_DIR [RESULT ...]
The rows are the study's cases (its varied keys first); RESULT defaults to the sawing
rate, the front mean rate, kerf and crack-affected width, events and the largest force.
Standard library only.
"""
import csv
import os
import sys

DEFAULT = ["sawing_rate_um_s", "front_mean_rate_um_s", "kerf_width_um", "crack_width_um",
           "window_events", "max_event_force_mN", "converged"]


def fmt(mean, std, n):
    m, s = float(mean), float(std)
    text = f"{m:.4g}" if abs(m) >= 100 else f"{m:.3g}"  # widths: to 0.1 um
    if n < 2 or s != s:  # one seed (or no spread): the value alone
        return text
    return f"{text} ± {s:.2g}"


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    root = sys.argv[1]
    results = sys.argv[2:] or DEFAULT
    with open(os.path.join(root, "sweep_mean.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{root}: sweep_mean.csv has no rows")
    cols = list(rows[0].keys())
    keys = cols[cols.index("id") + 1:cols.index("n_seeds")] if "n_seeds" in cols else []
    print("| " + " | ".join(keys + ["seeds"] + results) + " |")
    print("|" + "---|" * (len(keys) + 1 + len(results)))
    for r in rows:
        n = int(float(r["n_seeds"]))
        cells = [r[k] for k in keys] + [str(n)]
        for res in results:
            cells.append(fmt(r[res + "_mean"], r[res + "_std"], n) if res + "_mean" in r else "–")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
