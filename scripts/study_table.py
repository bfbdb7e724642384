#!/usr/bin/env python3
"""Markdown table of a kerf sweep: mean +- sample std over the seeds (sweep_mean.csv).

Usage: scripts/study_table.py SWEEP_DIR [RESULT ...]
The rows are the study's cases (its varied keys first); RESULT defaults to the sawing
rate, the front mean rate, kerf and crack-affected width, events and the largest force.
Reads the study with the Python module kerf (installed by scripts/setup.sh).
"""
import math
import sys

import kerf

DEFAULT = ["sawing_rate_um_s", "front_mean_rate_um_s", "kerf_width_um", "crack_width_um",
           "window_events", "max_event_force_mN", "converged"]


def fmt(mean, std, n):
    m, s = float(mean), float(std)
    text = f"{m:.4g}" if abs(m) >= 100 else f"{m:.3g}"  # widths: to 0.1 um
    if n < 2 or math.isnan(s):  # one seed (or no spread): the value alone
        return text
    return f"{text} ± {s:.2g}"


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    study = kerf.Study.open(sys.argv[1])
    results = sys.argv[2:] or DEFAULT
    means, keys = study.means, study.keys
    if means.empty:
        raise SystemExit(f"{sys.argv[1]}: sweep_mean.csv has no rows")
    print("| " + " | ".join(keys + ["seeds"] + results) + " |")
    print("|" + "---|" * (len(keys) + 1 + len(results)))
    for _, r in means.iterrows():
        n = int(r["n_seeds"])
        cells = [str(r[k]) for k in keys] + [str(n)]
        for res in results:
            cells.append(fmt(r[res + "_mean"], r[res + "_std"], n) if res + "_mean" in r else "–")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
