#!/usr/bin/env python3
"""Tables `kerf run --resume --branch` variants that continue one saved state.

Usage: scripts/branch_table.py FROM_STEP LABEL=RUN_DIR[@STEP] [LABEL=RUN_DIR[@STEP] ...]
(@STEP: this run's own FROM_STEP, for bases saved at different steps, e.g. seeds that
stopped at different steps.)

Each RUN_DIR is a copy of one base run continued from its checkpoint at step FROM_STEP
under changed keys (docs/VALIDATION.md, "stiffness and time step from one saved state").
For the steps after FROM_STEP it reports: the DEM time step, events per step, the event
force distribution (median / 90th percentile / max, mN), the grains' removed volume per
step (the sum of the events' V0 before the scale s), the wire-ingot closure's volume per
step, the wire's load share, and the feed per step. Then, per label, the mean over all
bases given with the same label (several seeds) and the ratio of each to the first label.
Only the standard library.
"""
import csv
import json
import os
import statistics
import sys
from collections import defaultdict


def quantile(xs, q):
    if not xs:
        return float("nan")
    s = sorted(xs)
    return s[min(len(s) - 1, int(q * (len(s) - 1) + 0.5))]


def branch_stats(run, from_step):
    with open(os.path.join(run, "steps.csv")) as f:
        steps = [r for r in csv.DictReader(f) if int(r["step"]) > from_step]
    with open(os.path.join(run, "events.csv")) as f:
        forces = [float(r["max_force_mN"]) for r in csv.DictReader(f) if int(r["step"]) > from_step]
    with open(os.path.join(run, "summary.json")) as f:
        summary = json.load(f)
    n = len(steps)
    if n == 0:
        raise SystemExit(f"{run}: no step after {from_step}")
    return {
        "steps": n,
        "dt_ps": float(summary["time_step_s"]) * 1e12,
        "events_per_step": sum(int(r["events"]) for r in steps) / n,
        "f_median": quantile(forces, 0.5),
        "f_p90": quantile(forces, 0.9),
        "f_max": max(forces) if forces else float("nan"),
        "grain_v0_per_step": sum(float(r["removed_volume_um3"]) for r in steps) / n,
        "wire_v_per_step": sum(float(r["wire_removed_volume_um3"]) for r in steps) / n,
        "wire_share": statistics.mean(float(r["wire_load_share"]) for r in steps),
        "feed_per_step": (float(steps[-1]["feed_um"]) - float(steps[0]["feed_um"])) / (n - 1)
        if n > 1 else float("nan"),
        "forces": forces,
        "events_list": [int(r["events"]) for r in steps],
        "v0_list": [float(r["removed_volume_um3"]) for r in steps],
    }


def main(argv):
    if len(argv) < 3:
        raise SystemExit(__doc__)
    from_step = int(argv[1])
    rows = []
    for arg in argv[2:]:
        label, run = arg.split("=", 1)
        start = from_step
        if "@" in run:
            run, at = run.rsplit("@", 1)
            start = int(at)
        rows.append((label, run, branch_stats(run, start)))
    cols = ["steps", "dt_ps", "events_per_step", "f_median", "f_p90", "f_max",
            "grain_v0_per_step", "wire_v_per_step", "wire_share", "feed_per_step"]
    head = ["variant", "run"] + cols
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for label, run, s in rows:
        print("| " + " | ".join([label, os.path.basename(run.rstrip("/"))] +
                                [f"{s[c]:.4g}" for c in cols]) + " |")
    # Per label over the seeds: events and volume pooled (sums over all steps), forces pooled.
    pooled = defaultdict(lambda: {"steps": 0, "events": 0.0, "v0": 0.0, "forces": [], "n": 0,
                                  "events_list": [], "v0_list": []})
    order = []
    for label, _, s in rows:
        if label not in pooled:
            order.append(label)
        p = pooled[label]
        p["steps"] += s["steps"]
        p["events"] += s["events_per_step"] * s["steps"]
        p["v0"] += s["grain_v0_per_step"] * s["steps"]
        p["forces"] += s["forces"]
        p["events_list"] += s["events_list"]
        p["v0_list"] += s["v0_list"]
        p["n"] += 1
    print()
    print("| variant | runs | steps | events/step | ratio to " + order[0] +
          " | grain V0/step [um^3] | ratio | event force median / p90 / max [mN] |")
    print("|---|---|---|---|---|---|---|---|")
    ref = pooled[order[0]]
    for label in order:
        p = pooled[label]
        ev, v0 = p["events"] / p["steps"], p["v0"] / p["steps"]
        ev_ref, v0_ref = ref["events"] / ref["steps"], ref["v0"] / ref["steps"]
        print(f"| {label} | {p['n']} | {p['steps']} | {ev:.3g} | {ev / ev_ref:.3g} | {v0:.4g} | "
              f"{v0 / v0_ref:.3g} | {quantile(p['forces'], 0.5):.3g} / "
              f"{quantile(p['forces'], 0.9):.3g} / {max(p['forces']):.3g} |")
    # The same ratios with two standard errors over the pooled steps (each step one sample;
    # steps of one run are correlated, so read these as a lower bound of the uncertainty),
    # the ratio's by propagation of the two relative errors.
    def two_se(xs):
        return 2.0 * statistics.stdev(xs) / len(xs) ** 0.5 if len(xs) > 1 else float("nan")

    print()
    print("| variant | steps | events/step +- 2 SE | ratio +- 2 SE | grain V0/step +- 2 SE [um^3] |"
          " ratio +- 2 SE |")
    print("|---|---|---|---|---|---|")
    for label in order:
        p = pooled[label]
        cells = []
        for key in ("events_list", "v0_list"):
            m, e = statistics.mean(p[key]), two_se(p[key])
            mr, er = statistics.mean(ref[key]), two_se(ref[key])
            r = m / mr
            re = r * ((e / m) ** 2 + (er / mr) ** 2) ** 0.5 if label != order[0] else 0.0
            cells += [f"{m:.4g} +- {e:.2g}", f"{r:.3g} +- {re:.2g}"]
        print(f"| {label} | {p['steps']} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv)
