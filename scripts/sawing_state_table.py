#!/usr/bin/env python3
"""The sawing-state checks of docs/VALIDATION.md from a `kerf sweep` directory.

Usage: scripts/sawing_state_table.py SWEEP_DIR

For every case and seed: how the run ended, how often the wire rested on the ingot in the
window, the largest event force against the lapping force p d_w L, the longest partition at
the end against its initial length, the window's removal rate against the run's, and the
rates. Then the means with 2-standard-error intervals over the seeds per case (the
Preston check: non-overlapping intervals from 0.1 to 0.7 MPa and from 5 to 20 m/s), with
the kerf width and the crack-affected margin (crack minus kerf width), the window's events
per step and its event forces (median, 90th percentile, largest; the seeds pooled). A case is what the
sweep varied (its directory name without the seed), so the same table serves every study
(examples/*_reduced.toml), not only the pressure and speed grid.
Reads the runs with the Python module kerf (installed by scripts/setup.sh).
"""
import math
import os
import re
import statistics
import sys
from collections import defaultdict

import numpy as np

import kerf


def profile_lengths(profile):
    """Partition lengths [um] of the first and the last block of profile.csv."""
    def lengths(step):
        block = profile[profile["step"] == step]
        return list(np.hypot(np.diff(block["x_um"]), np.diff(block["y_um"])))

    return lengths(profile["step"].min()), lengths(profile["step"].max())


def window_forces(events, steps, window):
    """The largest forces [mN] of the events of the evaluated window (the last `window` steps)."""
    return list(events.loc[events["step"] > steps - window, "max_force_mN"])


def main(sweep):
    cases = os.path.join(sweep, "cases")
    rows = []
    for name in sorted(os.listdir(cases)):
        run = kerf.Run(os.path.join(cases, name))
        if not (run.dir / "summary.json").is_file():
            continue
        j = run.summary
        l0, l1 = profile_lengths(run.profile)
        stretch = max(b / a for a, b in zip(l0, l1))
        lap = j["lapping_force_N"] * 1e3
        label = re.sub(r"^c\d+-", "", name.rsplit("-s", 1)[0])
        rows.append(
            {
                "case": label,
                "p": j["pressure_MPa"],
                "v": j["wire_speed_m_s"],
                "seed": int(name.rsplit("-s", 1)[1]),
                "steps": j["steps"],
                "stop": j["stop_reason"],
                "bearing": j["window_wire_bearing_steps"],
                "resting": j["window_wire_contact_steps"],
                "load": j["window_wire_load_share"],
                "wire_removal": j["window_wire_removal_share"],
                "force_ratio": j["max_event_force_mN"] / lap,
                "stretch": stretch,
                "win_run": j["window_removal_rate_um3_s"] / j["run_removal_rate_um3_s"]
                if j["run_removal_rate_um3_s"] > 0
                else float("nan"),
                "removal": j["run_removal_rate_um3_s"],
                "rate": j["sawing_rate_um_s"],
                "feed": j["feed_rate_um_s"],
                "kerf": j["kerf_width_um"],
                "crack": j["crack_width_um"],
                "margin": j["crack_width_um"] - j["kerf_width_um"],
                "events": j["window_events"],
                "events_per_step": j["window_events"] / j["window_steps"],
                "forces": window_forces(run.events, j["steps"], j["window_steps"]),
                "wall": j["wall_time_s"],
            }
        )
    print("| case | p [MPa] | v [m/s] | seed | steps | stop | wire rests (bearing / at step end) of 30 "
          "| wire load share | wire removal share | max event F / F_L | longest partition / initial "
          "| window / run removal | run removal [um^3/s] | sawing rate [um/s] | feed rate [um/s] "
          "| kerf [um] | wall [s] |")
    print("|" + "---|" * 17)
    for r in rows:
        print(f"| {r['case']} | {r['p']:g} | {r['v']:g} | {r['seed']} | {r['steps']} | {r['stop']} "
              f"| {r['bearing']} / {r['resting']} | {r['load']:.2f} | {r['wire_removal']:.2f} "
              f"| {r['force_ratio']:.2f} | {r['stretch']:.2f} | {r['win_run']:.2f} "
              f"| {r['removal']:.0f} | {r['rate']:.3g} | {r['feed']:.3g} | {r['kerf']:.1f} "
              f"| {r['wall']:.0f} |")
    groups = defaultdict(list)
    for r in rows:
        groups[r["case"]].append(r)

    def mean_2se(values):
        m = statistics.mean(values)
        if len(values) < 2:
            return m, float("nan")
        return m, 2 * statistics.stdev(values) / math.sqrt(len(values))

    print()
    print("| case | seeds | run removal [um^3/s] (mean ± 2 SE) | sawing rate [um/s] "
          "| feed rate [um/s] | window events | kerf [um] | crack - kerf [um] "
          "| stationary sawing | events / step | window event force p50 / p90 / max [mN] "
          "(seeds pooled) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for case, rs in groups.items():
        out = []
        for k in ("removal", "rate", "feed", "events", "kerf", "margin"):
            m, e = mean_2se([r[k] for r in rs])
            out.append(f"{m:.3g} ± {e:.2g}")
        stat = sum(r["stop"] == "stationary_sawing" for r in rs)
        eps = sum(r["events_per_step"] for r in rs) / len(rs)
        forces = [x for r in rs for x in r["forces"]]
        # Median and 90th percentile interpolated between order statistics ("inclusive");
        # scripts/branch_table.py takes the nearest rank instead, as its tables were made.
        fq = (f"{statistics.median(forces):.2f} / "
              f"{statistics.quantiles(forces, n=10, method='inclusive')[8]:.2f} / {max(forces):.2f}"
              if len(forces) >= 2 else "–")
        print(f"| {case} | {len(rs)} | " + " | ".join(out) + f" | {stat} of {len(rs)} "
              f"| {eps:.2f} | {fq} |")
    n = len(rows)
    print()
    print(f"cases x seeds: {n}; wire resting in <= 3 of 30: "
          f"{sum(r['bearing'] <= 3 for r in rows)}; max event force <= 3 F_L: "
          f"{sum(r['force_ratio'] <= 3 for r in rows)}; no partition > 2x its length: "
          f"{sum(r['stretch'] <= 2 for r in rows)}; window removal >= half the run's: "
          f"{sum(r['win_run'] >= 0.5 for r in rows)}; stationary sawing: "
          f"{sum(r['stop'] == 'stationary_sawing' for r in rows)}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
