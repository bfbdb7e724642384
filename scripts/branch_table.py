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
bases given with the same label (several seeds), with two standard errors over the pooled
steps, and the ratio of each to the first label.
Reads the runs with the Python module kerf (installed by scripts/setup.sh).
"""
import os
import statistics
import sys
from collections import defaultdict

import kerf


def quantile(xs, q):
    if not xs:
        return float("nan")
    s = sorted(xs)
    return s[min(len(s) - 1, int(q * (len(s) - 1) + 0.5))]


def branch_stats(run, from_step):
    r = kerf.Run.open(run)
    steps, events = r.steps, r.events
    steps = steps[steps["step"] > from_step]
    forces = list(events.loc[events["step"] > from_step, "max_force_mN"])
    n = len(steps)
    if n == 0:
        raise SystemExit(f"{run}: no step after {from_step}")
    feed = list(steps["feed_um"])
    return {
        "steps": n,
        "dt_ps": float(r.summary["time_step_s"]) * 1e12,
        "events_per_step": steps["events"].sum() / n,
        "f_median": quantile(forces, 0.5),
        "f_p90": quantile(forces, 0.9),
        "f_max": max(forces) if forces else float("nan"),
        "grain_v0_per_step": steps["removed_volume_um3"].sum() / n,
        "wire_v_per_step": steps["wire_removed_volume_um3"].sum() / n,
        "wire_share": statistics.mean(steps["wire_load_share"]),
        "feed_per_step": (feed[-1] - feed[0]) / (n - 1) if n > 1 else float("nan"),
        "forces": forces,
        "events_list": [int(e) for e in steps["events"]],
        "v0_list": list(steps["removed_volume_um3"]),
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
    # Per label over the seeds: the steps pooled (events and volume per step, each step one
    # sample, with two standard errors; steps of one run are correlated, so read these as a
    # lower bound of the uncertainty; a ratio's by propagation of the two relative errors),
    # and the events' forces pooled.
    pooled = defaultdict(lambda: {"n": 0, "events_list": [], "v0_list": [], "forces": []})
    order = []
    for label, _, s in rows:
        if label not in pooled:
            order.append(label)
        p = pooled[label]
        for key in ("events_list", "v0_list", "forces"):
            p[key] += s[key]
        p["n"] += 1

    def mean_2se(xs):
        m = statistics.mean(xs)
        return m, (2.0 * statistics.stdev(xs) / len(xs) ** 0.5 if len(xs) > 1 else float("nan"))

    print()
    print("| variant | runs | steps | events/step +- 2 SE | ratio to " + order[0] +
          " +- 2 SE | grain V0/step +- 2 SE [um^3] | ratio +- 2 SE |"
          " event force median / p90 / max [mN] |")
    print("|---|---|---|---|---|---|---|---|")
    ref = pooled[order[0]]
    for label in order:
        p = pooled[label]
        cells = []
        for key in ("events_list", "v0_list"):
            (m, e), (mr, er) = mean_2se(p[key]), mean_2se(ref[key])
            r = m / mr
            re = r * ((e / m) ** 2 + (er / mr) ** 2) ** 0.5 if label != order[0] else 0.0
            cells += [f"{m:.4g} +- {e:.2g}", f"{r:.3g} +- {re:.2g}"]
        forces = p["forces"]
        print(f"| {label} | {p['n']} | {len(p['events_list'])} | " + " | ".join(cells) +
              f" | {quantile(forces, 0.5):.3g} / {quantile(forces, 0.9):.3g} / "
              f"{max(forces) if forces else float('nan'):.3g} |")

if __name__ == "__main__":
    main(sys.argv)
