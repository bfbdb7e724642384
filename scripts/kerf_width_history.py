#!/usr/bin/env python3
"""How a run's kerf width, feed and wire-ingot gap evolve (whether a run's kerf still widens).

    scripts/kerf_width_history.py [--every N] [--window W] RUN_DIR [RUN_DIR ...]

For each run directory, one Markdown row every N steps (default 20) from its steps.csv:
the kerf width, the wire's feed, the wire-ingot gap, the wire's share of the load, and,
over the W steps before (default 30, the stop rule's window), the widening per step, the
feed per step and their ratio, the quantity `process.max_kerf_widening_per_feed` bounds.
Reads the run with the Python module kerf (installed by scripts/setup.sh).
"""
import argparse
import pathlib
import sys

import kerf


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=pathlib.Path)
    p.add_argument("--every", type=int, default=20, help="a row every this many steps")
    p.add_argument("--window", type=int, default=30, help="steps of the trailing window")
    a = p.parse_args()
    if a.every < 1 or a.window < 1:
        print("kerf_width_history: --every and --window must be at least 1", file=sys.stderr)
        return 2
    print("| run | step | kerf width [um] | feed [um] | wire-ingot gap [um] | wire load share |"
          " widening / step [um] | feed / step [um] | widening / feed |")
    print("|---|---|---|---|---|---|---|---|---|")
    for run in a.runs:
        try:
            steps = kerf.Run.open(run).steps
        except OSError as e:
            print(f"kerf_width_history: {run}: {e}", file=sys.stderr)
            return 2
        width, feed = list(steps["kerf_width_um"]), list(steps["feed_um"])
        load = steps["wire_load_share"] if "wire_load_share" in steps else [0.0] * len(steps)
        for i, step in enumerate(steps["step"]):
            if step % a.every != 0 and i != len(steps) - 1:
                continue
            lo = max(0, i - a.window + 1)
            span = width[lo:i + 1]
            widen = max(span) - min(span)
            fed = feed[i] - (feed[lo - 1] if lo > 0 else 0.0)
            n = i - lo + 1
            ratio = f"{widen / fed:.3f}" if fed > 0 else "-"
            print(f"| {run.name} | {step} | {width[i]:.2f} | {feed[i]:.2f} | "
                  f"{steps['wire_gap_um'][i]:.2f} | {load[i]:.2f} | "
                  f"{widen / n:.3f} | {fed / n:.3f} | {ratio} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
