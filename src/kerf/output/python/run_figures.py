"""kerf figures (paper Figs. 5, 6, 7, 9) from the files of a run directory.

Usage: python3 run_figures.py RUN_DIR   -> RUN_DIR/figures/fig*.png
Embedded in kerf at build time (kerf report, kerf run); needs numpy and matplotlib (Agg backend).
"""
import csv
import json
import math
import os
import sys

REQUIRED = ["steps.csv", "partitions.csv", "profile.csv", "forces.csv"]

if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit("usage: run_figures.py RUN_DIR")
    # Check the inputs before the (slow) matplotlib import, to fail fast and clearly.
    missing = [f for f in REQUIRED if not os.path.isfile(os.path.join(sys.argv[1], f))]
    if missing:
        raise SystemExit(f"run directory '{sys.argv[1]}' lacks {', '.join(missing)}")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Patch  # noqa: E402

DPI = 150  # figure sizes below are in inches: 8 x 5 in -> 1200 x 750 px
GRAIN_FACE, GRAIN_EDGE = "#d9a441", "#7a5a1a"


def read_csv(path, required):
    """Columns of a CSV file as numpy arrays (text columns stay lists)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise SystemExit(f"{path}: empty file, no header")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        raise SystemExit(f"{path}: missing columns {missing}; has {header}")
    data = [r for r in rows[1:] if len(r) == len(header)]
    cols = {}
    for i, name in enumerate(header):
        values = [r[i] for r in data]
        try:
            cols[name] = np.array([float(v) for v in values], dtype=float)
        except ValueError:
            cols[name] = values
    return cols


def save(fig, out_dir, name):
    fig.savefig(os.path.join(out_dir, name), dpi=DPI)
    plt.close(fig)


def finish(ax, fig, out_dir, name, xlabel, ylabel, title, loc="best"):
    """Labels, grid and legend of a one-panel figure; then it is saved."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=9, loc=loc)
    save(fig, out_dir, name)


def grains_patches(grains):
    return PatchCollection(
        [Circle((x, y), 0.5 * d) for x, y, d in zip(grains["x_um"], grains["y_um"], grains["d_eq_um"])],
        facecolor=GRAIN_FACE, edgecolor=GRAIN_EDGE, linewidths=0.3, alpha=0.85)


def fig05_cross_section(run, out_dir, summary):
    prof = read_csv(os.path.join(run, "profile.csv"), ["step", "vertex", "x_um", "y_um"])
    steps = prof["step"]
    first, last = steps.min(), steps.max()
    d_w = float(summary.get("wire_diameter_um", 140.0))
    start_c = summary.get("wire_centre_start_um", [0.0, 0.0])
    end_c = summary.get("wire_centre_end_um", start_c)
    panels = [("Initial", first, "grains_start.csv", start_c),
              ("Final", last, "grains_end.csv", end_c)]
    # Shared limits: every profile vertex and both wire circles, with a margin.
    r_w = 0.5 * d_w
    xs = np.r_[prof["x_um"], start_c[0] - r_w, start_c[0] + r_w, end_c[0] - r_w, end_c[0] + r_w]
    ys = np.r_[prof["y_um"], start_c[1] - r_w, start_c[1] + r_w, end_c[1] - r_w, end_c[1] + r_w]
    pad = 0.12 * max(xs.max() - xs.min(), ys.max() - ys.min(), 1e-9)
    x_lo, x_hi, y_lo, y_hi = xs.min() - pad, xs.max() + pad, ys.min() - pad, ys.max() + pad
    fig, axes = plt.subplots(1, 2, figsize=(11, 6.2), sharex=True, sharey=True,
                             layout="constrained")
    for ax, (title, step, grains_file, centre) in zip(axes, panels):
        sel = steps == step
        order = np.argsort(prof["vertex"][sel], kind="stable")
        x, y = prof["x_um"][sel][order], prof["y_um"][sel][order]
        # The ingot is the material outside the kerf: close the profile around the top.
        mid = 0.5 * (x.min() + x.max())
        side_last = x_hi if x[-1] >= mid else x_lo
        side_first = x_hi if x[0] >= mid else x_lo
        ax.fill(np.r_[x, side_last, side_last, side_first, side_first],
                np.r_[y, y[-1], y_hi, y_hi, y[0]], color="#c9ced6", lw=0, zorder=0,
                label="ingot (Si)")
        ax.plot(x, y, color="#303845", lw=1.4, marker=".", ms=4, label="profile (partition ends)", zorder=3)
        grains_path = os.path.join(run, grains_file)
        n_grains = 0
        if os.path.exists(grains_path):
            grains = read_csv(grains_path, ["x_um", "y_um", "d_eq_um"])
            n_grains = len(grains["x_um"])
            if n_grains:
                ax.add_collection(grains_patches(grains))
        ax.add_patch(Circle((centre[0], centre[1]), r_w, facecolor="#8fa3bf",
                            edgecolor="#2d4463", lw=1.2, alpha=0.55, zorder=1, label="wire"))
        ax.set_aspect("equal")
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(y_lo, y_hi)
        ax.set_title(f"{title}: step {int(step)}, {n_grains} grains")
        ax.set_xlabel("x [µm]")
    axes[0].set_ylabel("y [µm]")
    handles, labels = axes[1].get_legend_handles_labels()
    handles.append(Patch(facecolor=GRAIN_FACE, edgecolor=GRAIN_EDGE))
    labels.append("grains (circles of d_eq)")
    axes[1].legend(handles, labels, loc="lower right", fontsize=8)
    fig.suptitle("Cross-section at start and end (paper Fig. 5)")
    save(fig, out_dir, "fig05_cross_section.png")


def fig06_kerf_width(run, out_dir, summary):
    s = read_csv(os.path.join(run, "steps.csv"), ["step", "kerf_width_um", "crack_width_um"])
    window = int(summary.get("window_steps", 30))
    step, kerf, crack = s["step"], s["kerf_width_um"], s["crack_width_um"]
    fig, ax = plt.subplots(figsize=(8, 5), layout="constrained")
    ax.plot(step, kerf, color="#1f4e9c", lw=1.4, label="kerf width")
    ax.plot(step, crack, color="#c0392b", lw=1.4, label="crack-affected width")
    w = slice(max(0, len(step) - window), len(step))
    ax.plot(step[w], kerf[w], "o", color="#1f4e9c", ms=3.5,
            label=f"evaluation window (last {min(window, len(step))} steps)")
    ax.plot(step[w], crack[w], "o", color="#c0392b", ms=3.5)
    finish(ax, fig, out_dir, "fig06_kerf_width.png", "process step", "width [µm]",
           "Kerf width per process step (paper Fig. 6)")


def front_mask(run, part, angle, summary):
    """Which partitions lie on the circular front (the ones the sine is fitted over)."""
    fit = summary.get("sine_fit", {})
    if "partitions" in fit:  # [first, last], 1-based, inclusive
        lo, hi = fit["partitions"]
        return (part >= lo) & (part <= hi)
    # The run's config.toml: partitions flank+1 .. flank+front are the front (MODEL.md 7).
    try:
        import tomllib
        with open(os.path.join(run, "config.toml"), "rb") as f:
            ingot = tomllib.load(f)["ingot"]
        flank, front = int(ingot["flank_partitions"]), int(ingot["front_partitions"])
        return (part > flank) & (part <= flank + front)
    except Exception:  # no config (or Python < 3.11): fall back on the angles
        pass
    # Outward normal angles: the flanks face 0 and 180 degrees, the front lies between.
    return (angle > 0.5) & (angle < 179.5)


def fig07_partition_rates(run, out_dir, summary):
    p = read_csv(os.path.join(run, "partitions.csv"), ["step", "partition", "angle_deg", "rate_um_s"])
    window = int(summary.get("window_steps", 30))
    steps = np.unique(p["step"])
    in_window = np.isin(p["step"], steps[-window:])
    parts = np.unique(p["partition"][in_window])
    mean = np.array([p["rate_um_s"][in_window & (p["partition"] == k)].mean() for k in parts])
    angle = np.array([p["angle_deg"][in_window & (p["partition"] == k)][0] for k in parts])
    fig, ax = plt.subplots(figsize=(8, 5), layout="constrained")
    ax.plot(parts, mean, "-o", color="#1f4e9c", ms=3, lw=1.4,
            label=f"DEM, mean over last {min(window, len(steps))} steps")
    fit = summary.get("sine_fit")
    if fit:
        a, b, c = (float(fit[k]) for k in ("a_um_s", "b_um_s", "c_um_s"))
        front = front_mask(run, parts, angle, summary)
        if front.sum() >= 2:
            # The angles of the fit: each front partition's nominal angle pi (1 - (j + 1/2) / N)
            # in the layout (docs/MODEL.md 3), linear in the partition number, not the
            # direction its element faces after many updates (angle_deg).
            lo, hi = parts[front].min(), parts[front].max()
            kf = np.linspace(lo, hi, 400)
            th = np.pi * (1.0 - (kf - lo + 0.5) / (hi - lo + 1))
            ax.plot(kf, a * np.sin(th) + b * np.cos(th) + c, "--", color="#c0392b", lw=1.4,
                    label="fitted a sin θ + b cos θ + c")
            peak = math.hypot(a, b) + c
            ax.axhline(peak, color="#c0392b", lw=0.6, ls=":",
                       label=f"fitted maximum {peak:.3g} µm/s")
    finish(ax, fig, out_dir, "fig07_partition_rates.png", "partition",
           "material removal rate [µm/s]", "Removal rate of the partitions (paper Fig. 7)")


def fig09_normal_forces(run, out_dir, summary):
    f = read_csv(os.path.join(run, "forces.csv"), ["time_s", "force_mN"])
    crit = float(summary.get("critical_force_mN", 3.0))
    fig, ax = plt.subplots(figsize=(8, 5), layout="constrained")
    t_ms, force = f["time_s"] * 1e3, f["force_mN"]
    above = force >= crit
    ax.plot(t_ms[~above], force[~above], ".", ms=2, color="#1f4e9c", alpha=0.6,
            label=f"grain–ingot normal force ({len(t_ms)} samples)")
    ax.plot(t_ms[above], force[above], ".", ms=3, color="#c0392b",
            label=f"above the critical force ({int(above.sum())})")
    ax.axhline(crit, color="#c0392b", lw=1.2, ls="--", label=f"critical force {crit:g} mN")
    ax.set_ylim(bottom=0.0)
    finish(ax, fig, out_dir, "fig09_normal_forces.png", "time [ms]", "normal contact force [mN]",
           "Normal contact forces, grains on the ingot (paper Fig. 9)", loc="upper right")


def main():
    run = sys.argv[1]
    summary_path = os.path.join(run, "summary.json")
    summary = {}
    if os.path.exists(summary_path):
        with open(summary_path) as f:
            summary = json.load(f)
    out_dir = os.path.join(run, "figures")
    os.makedirs(out_dir, exist_ok=True)
    fig05_cross_section(run, out_dir, summary)
    fig06_kerf_width(run, out_dir, summary)
    fig07_partition_rates(run, out_dir, summary)
    fig09_normal_forces(run, out_dir, summary)


if __name__ == "__main__":
    main()
