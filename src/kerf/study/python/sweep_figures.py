"""kerf sweep figures (paper Figs. 3, 4, 8, 11-13, 15, 16, 18, 19).

Usage: python3 kerf_sweep_figures.py SWEEP_DIR X CURVES RESULTS  -> SWEEP_DIR/figures/*.png
X, CURVES: study keys (CURVES may be ""); RESULTS: comma-separated summary fields.
Written by kerf sweep (source: src/kerf/study/python/sweep_figures.py); needs matplotlib (Agg backend).
"""
import csv
import math
import os
import sys

if len(sys.argv) != 5:
    raise SystemExit("usage: kerf_sweep_figures.py SWEEP_DIR X CURVES RESULTS")
root, xkey, ckey, results = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split(",")
path = os.path.join(root, "sweep_mean.csv")
if not os.path.isfile(path):
    raise SystemExit(f"{path}: missing")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 150
LABELS = {
    "wire.pressure_MPa": "lapping pressure [MPa]",
    "wire.speed_m_s": "wire speed [m/s]",
    "grains.count": "grain count",
    "grains.grit": "grit",
    "grains.shape": "grain shape",
    "grains.debris_volume_fraction": "debris volume fraction",
    "sawing_rate_um_s": "sawing rate [um/s]",
    "rate_per_wire_speed": "sawing rate / wire speed",
    "kerf_width_um": "kerf width [um]",
    "crack_width_um": "crack-affected width [um]",
    "front_mean_rate_um_s": "mean removal rate of the front partitions [um/s]",
    "mean_kerf_width_um": "kerf width, mean over the evaluated steps [um]",
    "kerf_widening_um": "kerf width at the end minus the initial kerf's [um]",
    "window_events": "removal events in the evaluated steps",
    "max_event_force_mN": "largest event force in the evaluated steps [mN]",
    "wire_gap_um": "gap between wire and ingot at the end [um]",
    "window_wire_contact_steps": "evaluated steps ending with the wire on the ingot",
    "window_removal_rate_um3_s": "removed volume per time, evaluated steps [um^3/s]",
    "run_removal_rate_um3_s": "removed volume per time, whole run [um^3/s]",
    "feed_rate_um_s": "time-consistent feed rate [um/s]",
    "time_weighted_sawing_rate_um_s": "time-weighted sawing rate [um/s]",
    "sine_offset_um_s": "fitted sine's offset c [um/s]",
    "equivalent_feed_rate_um_s": "volume-equivalent feed rate [um/s]",
    "window_wire_load_share": "share of the load on the wire-ingot contact",
    "window_wire_removal_share": "share of the removal by the wire-ingot contact (Preston)",
    "front_lag_fraction": "wire-ingot gap closing per unit of feed, fitted over the window",
    "window_wire_bearing_steps": "evaluated steps with the wire resting on the ingot",
    "steps": "process steps",
    "grains_lost": "grains lost",
    "wall_time_s": "wall time [s]",
}

with open(path, newline="") as f:
    rows = list(csv.DictReader(f))


def num(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def ordered(values):
    """Distinct values, numerically sorted when they are numbers, else in file order."""
    seen = []
    for v in values:
        if v not in seen:
            seen.append(v)
    if all(not math.isnan(num(v)) for v in seen):
        seen.sort(key=num)
    return seen


xs = ordered([r.get(xkey, "") for r in rows]) if xkey else [""]
numeric_x = xkey and all(not math.isnan(num(v)) for v in xs)


def xpos(v):
    return num(v) if numeric_x else xs.index(v)


curves = ordered([r[ckey] for r in rows]) if ckey else [None]
colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]


def series(curve, result):
    pts = [r for r in rows if curve is None or r[ckey] == curve]
    pts.sort(key=lambda r: xpos(r.get(xkey, "")) if xkey else 0)
    x = [xpos(r.get(xkey, "")) if xkey else 0 for r in pts]
    y = [num(r[result + "_mean"]) for r in pts]
    e = [num(r[result + "_std"]) for r in pts]
    e = [0.0 if math.isnan(v) else v for v in e]  # one seed: no spread to show
    return x, y, e


def curve_label(curve):
    return f"{LABELS.get(ckey, ckey)} = {curve}" if curve is not None else None


def finish(ax, fig, name, xaxis_is_key):
    if not numeric_x and xkey:
        (ax.set_yticks if not xaxis_is_key else ax.set_xticks)(range(len(xs)))
        (ax.set_yticklabels if not xaxis_is_key else ax.set_xticklabels)(xs)
    ax.grid(alpha=0.3)
    if ckey:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(root, "figures", name), dpi=DPI)
    plt.close(fig)


os.makedirs(os.path.join(root, "figures"), exist_ok=True)
# Figs. 3, 8, 12, 15, 18: removal rate / wire speed on x, lapping pressure on y.
if "rate_per_wire_speed" in results:
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, c in enumerate(curves):
        x, y, e = series(c, "rate_per_wire_speed")
        ax.errorbar(y, x, xerr=e, marker="o", capsize=3, color=colours[k % len(colours)],
                    label=curve_label(c))
    ax.set_xlabel(LABELS["rate_per_wire_speed"])
    ax.set_ylabel(LABELS.get(xkey, xkey))
    finish(ax, fig, "fig_rate.png", False)
# Figs. 4, 11, 13, 16, 19: kerf width (solid) and crack-affected width (dashed) vs x.
if "kerf_width_um" in results or "crack_width_um" in results:
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, c in enumerate(curves):
        col = colours[k % len(colours)]
        for result, style, what in (("kerf_width_um", "-", "kerf"), ("crack_width_um", "--", "crack")):
            if result not in results:
                continue
            x, y, e = series(c, result)
            lab = curve_label(c)
            ax.errorbar(x, y, yerr=e, linestyle=style, marker="o", capsize=3, color=col,
                        label=f"{what}, {lab}" if lab else what)
    ax.set_xlabel(LABELS.get(xkey, xkey))
    ax.set_ylabel("width [um] (solid: kerf, dashed: crack-affected)")
    finish(ax, fig, "fig_widths.png", True)
for result in results:
    if result in ("rate_per_wire_speed", "kerf_width_um", "crack_width_um"):
        continue
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, c in enumerate(curves):
        x, y, e = series(c, result)
        ax.errorbar(x, y, yerr=e, marker="o", capsize=3, color=colours[k % len(colours)],
                    label=curve_label(c))
    ax.set_xlabel(LABELS.get(xkey, xkey))
    ax.set_ylabel(LABELS.get(result, result))
    finish(ax, fig, f"fig_{result}.png", True)
