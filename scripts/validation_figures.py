#!/usr/bin/env python3
"""The figures and tables of docs/VALIDATION.md, from the sweep tables in docs/data/.

Usage: /usr/bin/python3 scripts/validation_figures.py [OUT_DIR]
  OUT_DIR defaults to docs/images/validation. Writes one PNG per finding there, and the
  tables that docs/VALIDATION.md, docs/USER-GUIDE.md and README.md (what runs cost) quote,
  each between the markers <!-- table NAME --> and <!-- end table -->: to OUT_DIR/tables.md
  when OUT_DIR is given, else to stdout. A test checks that the documents hold them
  exactly. Needs numpy and matplotlib (Debian's python3-numpy, python3-matplotlib).

Each data file is a `kerf sweep` sweep.csv (one row a case and seed). A value is the
mean over the seeds with two standard errors (2 s / sqrt(n), s the sample standard
deviation); the error bars of the figures are the same intervals.
"""
import csv
import math
import pathlib
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "data"
WINDOW_STEPS = 30  # the stop rule's window (process.window_steps of every study here)
# contact.geometry_refresh_steps of the width runs: the exact overlap every DEM step, or
# carried between exact ones at most 50 steps apart (quick's default).
GEOMETRY = {"1": "exact", "50": "carried (k = 50)"}


def read(name, **fixed):
    """Rows of docs/data/NAME as dicts; FIXED adds keys a study set for all its cases."""
    with open(DATA / name, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k, v in fixed.items():
            r.setdefault(k, str(v))
    return rows


def groups(rows, keys):
    """Rows grouped by the values of KEYS, in the order the values first appear."""
    out = {}
    for r in rows:
        out.setdefault(tuple(r[k] for k in keys), []).append(r)
    return out


def stats(values):
    """Mean and two standard errors (0 for one value)."""
    v = np.asarray(values, dtype=float)
    if len(v) < 2:
        return float(v.mean()), 0.0
    return float(v.mean()), float(2 * v.std(ddof=1) / math.sqrt(len(v)))


def fmt(mean, err):
    """mean ± err, both to the second significant digit of err."""
    if err <= 0 or not math.isfinite(err):
        return f"{mean:.3g}"
    decimals = max(0, 1 - math.floor(math.log10(err)))
    m, e = round(mean, decimals), round(err, decimals)
    if decimals == 0:  # round the integers to err's two digits too
        step = 10 ** max(0, math.floor(math.log10(err)) - 1)
        m, e = round(mean / step) * step, round(err / step) * step
        return f"{m:,.0f} ± {e:,.0f}".replace(",", " ")
    return f"{m:.{decimals}f} ± {e:.{decimals}f}"


def column(rows, key, scale=1.0):
    return [float(r[key]) * scale for r in rows]


def table_rows(rows, keys, labels, scale=1.0):
    """Markdown rows: the case's keys, seeds, then the measures of docs/VALIDATION.md."""
    head = labels + ["seeds", "run removal [µm³/s]", "fitted sawing rate [µm/s]",
                     "feed rate [µm/s]", "events / step", "largest event force [mN]",
                     "kerf [µm]", "crack − kerf [µm]", "stationary sawing"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for case, rs in groups(rows, keys).items():
        crack_margin = [float(r["crack_width_um"]) - float(r["kerf_width_um"]) for r in rs]
        cells = list(case) + [
            str(len(rs)),
            fmt(*stats(column(rs, "run_removal_rate_um3_s", scale))),
            fmt(*stats(column(rs, "sawing_rate_um_s"))),
            fmt(*stats(column(rs, "feed_rate_um_s"))),
            f"{np.mean(column(rs, 'window_events')) / WINDOW_STEPS:.1f}",
            fmt(*stats(column(rs, "max_event_force_mN"))),
            f"{np.mean(column(rs, 'kerf_width_um')):.1f}",
            fmt(*stats(crack_margin)),
            f"{sum(int(float(r['converged'])) for r in rs)} of {len(rs)}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def plot(path, rows, x, curves, ylabel, title, scale=1.0, key="run_removal_rate_um3_s",
         xlabel="lapping pressure [MPa]", categorical=False):
    """One curve per value of CURVES: mean ± 2 SE of KEY over the seeds against X."""
    fig, ax = plt.subplots(figsize=(5.5, 4))
    xs_all = []
    for label, rs in groups(rows, [curves]).items():
        pts = groups(rs, [x])
        xs = list(pts)
        xs_all += [k[0] for k in xs]
        pos = list(range(len(xs))) if categorical else [float(k[0]) for k in xs]
        m_e = [stats(column(v, key, scale)) for v in pts.values()]
        ax.errorbar(pos, [m for m, _ in m_e], yerr=[e for _, e in m_e], marker="o",
                    capsize=3, label=f"{curves.split('.')[-1]} = {label[0]}")
    if categorical:
        names = list(dict.fromkeys(xs_all))
        ax.set_xticks(range(len(names)), names)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title + "; mean ± 2 SE", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def widths_plot(path, rows):
    """Kerf and crack-affected width against pressure at 5 m/s, with the initial kerf."""
    rs = [r for r in rows if r["wire.speed_m_s"] == "5"]
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for key, label in (("kerf_width_um", "kerf width"), ("crack_width_um", "crack-affected width")):
        pts = groups(rs, ["wire.pressure_MPa"])
        m_e = [stats(column(v, key)) for v in pts.values()]
        ax.errorbar([float(k[0]) for k in pts], [m for m, _ in m_e], yerr=[e for _, e in m_e],
                    marker="o", capsize=3, label=label)
    ax.axhline(float(rs[0]["kerf_width_um"]) - float(rs[0]["kerf_widening_um"]), color="grey",
               ls="--", label="initial kerf")
    ax.set_xlabel("lapping pressure [MPa]")
    ax.set_ylabel("width [µm]")
    ax.set_title("widths against pressure, 5 m/s (quick, 3 seeds); mean ± 2 SE", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def save_step_plot(fig, ax, path, title, ylabel="kerf width [µm]"):
    """Labels an axis of a quantity against step, titles and saves the figure."""
    ax.set_xlabel("process step")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def width_starts_plot(path):
    """Kerf width against step of the runs from two initial widths (steps.csv rows of
    docs/data/width_starts_steps.csv, one run per side_gap_ratio and seed), and the table of
    where they stop (docs/data/width_starts_summary.csv, their summary.json fields)."""
    rows = read("width_starts_steps.csv")
    ends = read("width_starts_summary.csv")
    fig, ax = plt.subplots(figsize=(6, 4))
    colours = {}
    for (ratio, k, seed), rs in groups(rows, ["side_gap_ratio", "geometry_refresh_steps",
                                              "seed"]).items():
        label = None if (ratio, k) in colours else f"ingot.side_gap_ratio = {ratio}, {GEOMETRY[k]}"
        c = colours.setdefault((ratio, k), f"C{len(colours)}")
        ax.plot(column(rs, "step"), column(rs, "kerf_width_um"), color=c, lw=1, label=label)
        last = int(rs[-1]["step"])
        ax.axvspan(last - WINDOW_STEPS, last, color=c, alpha=0.04)
    save_step_plot(fig, ax, path, "quick, 0.1 MPa, 5 m/s, 3 seeds a start and contact geometry\n"
                   "(shaded: each run's last 30 steps, its stop window)")
    table = ["| ingot.side_gap_ratio | contact geometry | seeds | stationary | steps | "
             "kerf after step 1 [µm] | "
             "kerf width, stationary runs [µm] | crack-affected width, stationary runs [µm] | "
             "sine max / feed rate | v_eq / feed rate | the others: kerf at step 400 [µm], "
             "why |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    firsts = {key: float(v[0]["kerf_width_um"]) for key, v in
              groups(rows, ["side_gap_ratio", "geometry_refresh_steps", "seed"]).items()}
    widths = {}
    for (ratio, k), rs in groups(ends, ["ingot.side_gap_ratio",
                                        "contact.geometry_refresh_steps"]).items():
        done = [r for r in rs if r["stop_reason"] == "stationary_sawing"]
        others = [r for r in rs if r["stop_reason"] != "stationary_sawing"]
        widths[(ratio, k)] = column(done, "kerf_width_um")
        steps = [int(r["steps"]) for r in done]
        first = [firsts[(ratio, k, r["grains.seed"])] for r in rs]
        sine = [float(r["sawing_rate_um_s"]) / float(r["feed_rate_um_s"]) for r in done]
        veq = [float(r["equivalent_feed_rate_um_s"]) / float(r["feed_rate_um_s"]) for r in done]
        landed = ", ".join(f"{float(r['kerf_width_um']):.1f}" for r in others)
        why = (f"{landed}, the wire on the ingot in {', '.join(r['window_wire_bearing_steps'] for r in others)} "
               "of 30 window steps") if others else "–"
        table.append(f"| {ratio} | {GEOMETRY[k]} | {len(rs)} | {len(done)} | "
                     f"{', '.join(map(str, steps))} | "
                     f"{fmt(*stats(first))} | {fmt(*stats(widths[(ratio, k)]))} | "
                     f"{fmt(*stats(column(done, 'crack_width_um')))} | "
                     f"{', '.join(f'{x:.2f}' for x in sine)} | {', '.join(f'{x:.2f}' for x in veq)} | "
                     f"{why} |")
    wide = widths[("1.0", "1")]
    narrow = [w for (ratio, _), ws in widths.items() if ratio == "0.4" for w in ws]
    (ma, ea), (mb, eb) = stats(wide), stats(narrow)
    table.append("")
    table.append(f"Difference of the stationary kerf widths, side_gap_ratio 1.0 − 0.4 (the "
                 f"narrow start's stationary runs of both geometries pooled): "
                 f"{fmt(ma - mb, math.hypot(ea, eb))} µm ({len(wide)} and {len(narrow)} runs).")
    return table


def width_starts_front(path):
    """The front of the runs from two initial widths, seen from the wire's centre
    (docs/data/width_starts_front.csv, scripts/front_grains.py --csv --from 0 --to 180
    --bins 20 on their VTK steps: the gap along the middle ray of each 9-degree bin of the
    wire's lower half and the grain centres in it): a figure of the gap against angle at
    each run's last VTK step, and a table of the smallest gap and of the bins holding at
    most two grains."""
    rows = read("width_starts_front.csv")
    ends = {(r["ingot.side_gap_ratio"], r["contact.geometry_refresh_steps"], r["grains.seed"]): r
            for r in read("width_starts_summary.csv")}
    runs = groups(rows, ["side_gap_ratio", "geometry_refresh_steps", "seed"])
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    marks = (80, 160, 240)
    table = ["| ingot.side_gap_ratio | contact geometry | seed | how it ended | "
             + " | ".join(f"step {m}: smallest gap [µm], bins with ≤ 2 grains" for m in marks)
             + " | last VTK step: smallest gap, bins with ≤ 2 grains |",
             "|---|---|---|---|" + "---|" * (len(marks) + 1)]
    for (ratio, k, seed), rs in runs.items():
        end = ends[(ratio, k, seed)]
        stationary = end["stop_reason"] == "stationary_sawing"
        by_step = groups(rs, ["step"])
        cells = []
        for m in marks + (max(int(k[0]) for k in by_step),):
            b = by_step.get((str(m),))
            if b is None:
                cells.append("–")
                continue
            gaps = column(b, "gap_um")
            sparse = sum(int(r["grains"]) <= 2 for r in b)
            cell = f"{min(gaps):.1f}, {sparse}"
            if m not in marks:
                cell = f"{m}: {cell}"
            cells.append(cell)
        how = ("stationary" if stationary else
               f"wire on the ingot in {end['window_wire_bearing_steps']} of 30")
        table.append(f"| {ratio} | {GEOMETRY[k]} | {seed} | {how} | " + " | ".join(cells) + " |")
        last = by_step[(str(max(int(k[0]) for k in by_step)),)]
        mid = [(float(r["from_deg"]) + float(r["to_deg"])) / 2 for r in last]
        ax = axes[0 if stationary else 1]
        ax.plot(mid, column(last, "gap_um"), marker="o", ms=3, lw=1,
                label=f"side gap {ratio}, {GEOMETRY[k]}, seed {seed} (step {last[0]['step']})")
    for ax, title in zip(axes, ("stationary runs", "the wire on the ingot")):
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("angle about the wire's centre [°] (90: the apex)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("gap, wire to front [µm]")
    fig.suptitle("the front at each run's last VTK step (quick, 0.1 MPa, 5 m/s)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return table


def widths_against(path, stem, key, header, title, order=None):
    """The widths against one key on the default (docs/data/STEM_steps.csv and
    STEM_summary.csv: steps.csv rows and summary.json fields of three seeds a value, the
    key's value in the column named KEY without its section in the steps): a figure of the
    kerf width against step and a table of where the runs end, with the difference between
    the last and the first value. HEADER names the key's column, "p [MPa]" (a unit in
    brackets, or none); ORDER lists the values of a key that is not a number, first to last
    (numbers go by value)."""
    rows = read(f"{stem}_steps.csv")
    ends = read(f"{stem}_summary.csv")
    unit = header[header.index("[") + 1:-1] if "[" in header else ""
    rank = order.index if order else float
    fig, ax = plt.subplots(figsize=(6, 4))
    colours = {}
    for (value, seed), rs in groups(rows, [key.split(".")[1], "seed"]).items():
        label = None if value in colours else (f"{value} {unit}" if unit else f"{header} {value}")
        c = colours.setdefault(value, f"C{len(colours)}")
        ax.plot(column(rs, "step"), column(rs, "kerf_width_um"), color=c, lw=1, label=label)
    save_step_plot(fig, ax, path, title)
    table = [f"| {header} | seeds | stationary | kerf width at the end, all runs [µm] | "
             "kerf width, stationary runs [µm] | crack − kerf at the end [µm] | "
             "wire on the ingot, of 30 window steps | sine max / feed rate | v_eq / feed rate | "
             "events per front partition and step (mean) | window event force p50 / p90 / "
             "max [mN] (ranges over the runs) | longest partition / its initial length |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    final, crack = {}, {}
    for (p_mpa,), rs in sorted(groups(ends, [key]).items(), key=lambda kv: rank(kv[0][0])):
        done = [r for r in rs if r["stop_reason"] == "stationary_sawing"]
        final[p_mpa] = column(rs, "kerf_width_um")
        crack[p_mpa] = column(rs, "crack_width_um")
        margin = [float(r["crack_width_um"]) - float(r["kerf_width_um"]) for r in rs]
        ratio = lambda key: ", ".join(f"{float(r[key]) / float(r['feed_rate_um_s']):.2f}"
                                      for r in rs)
        rng = lambda key: f"{min(column(rs, key)):.2g}–{max(column(rs, key)):.2g}"
        longest = ", ".join(f"{float(r['longest_partition_ratio']):.2f}" for r in rs)
        table.append(
            f"| {p_mpa} | {len(rs)} | {len(done)} | {fmt(*stats(final[p_mpa]))} | "
            f"{fmt(*stats(column(done, 'kerf_width_um'))) if done else '–'} | "
            f"{fmt(*stats(margin))} | "
            f"{', '.join(r['window_wire_bearing_steps'] for r in rs)} | "
            f"{ratio('sawing_rate_um_s')} | {ratio('equivalent_feed_rate_um_s')} | "
            f"{np.mean(column(rs, 'front_events_per_partition_step_mean')):.2f} | "
            f"{rng('window_event_force_p50_mN')} / {rng('window_event_force_p90_mN')} / "
            f"{rng('window_event_force_max_mN')} | "
            f"{longest} |")
    if len(final) >= 2:
        lo, hi = sorted(final, key=rank)[0], sorted(final, key=rank)[-1]
        diff = lambda w: fmt(stats(w[hi])[0] - stats(w[lo])[0],
                             math.hypot(stats(w[hi])[1], stats(w[lo])[1]))
        table.append("")
        table.append(f"Differences at the end, {hi} − {lo}{' ' + unit if unit else ''} (all runs, "
                     f"stationary or not): kerf width {diff(final)} µm, crack-affected width "
                     f"{diff(crack)} µm.")
    return table


def preston(cases):
    """Rate per wire speed and Preston's coefficient k_p = v_eq / (p v_w) from the runs that
    stop as stationary sawing; CASES maps (p [MPa], v_w [m/s]) to its runs' summary rows.
    Mean ± 2 SE over the seeds (one run: its value)."""
    out = ["| p [MPa] | v_w [m/s] | stationary runs | v_eq [µm/s] | v_eq / v_w | "
           "k_p = v_eq / (p v_w) [Pa⁻¹] |", "|---|---|---|---|---|---|"]
    sci = lambda x: (f"{stats(x)[0]:.2g} ± {stats(x)[1]:.1g}" if len(x) > 1
                     else f"{stats(x)[0]:.2g}")
    for (p_mpa, v_w), runs in sorted(cases.items(), key=lambda kv: tuple(map(float, kv[0]))):
        rs = [r for r in runs if r["stop_reason"] == "stationary_sawing"]
        if not rs:
            continue
        veq = column(rs, "equivalent_feed_rate_um_s")
        per_vw = [v * 1e-6 / float(v_w) for v in veq]
        kp = [x / (float(p_mpa) * 1e6) for x in per_vw]
        out.append(f"| {p_mpa} | {v_w} | {len(rs)} of {len(runs)} | {fmt(*stats(veq))} | "
                   f"{sci(per_vw)} | {sci(kp)} |")
    return out


def pressure_preston():
    """Preston's coefficient from the pressure runs with footprint 3 (docs/data/
    pressure_widths_summary.csv, 5 m/s)."""
    return preston({(p_mpa, "5"): rs for (p_mpa,), rs in
                    groups(read("pressure_widths_summary.csv"), ["wire.pressure_MPa"]).items()})


def footprint6_preston():
    """Preston's coefficient on the default, footprint 6 (docs/data/footprint6_{pressure,
    speed}_widths_summary.csv; their 0.1 MPa, 5 m/s runs are one set)."""
    cases = {}
    for name, fixed_key, fixed in (("footprint6_pressure_widths_summary.csv", "wire.speed_m_s", "5"),
                                   ("footprint6_speed_widths_summary.csv", "wire.pressure_MPa", "0.1")):
        for r in read(name, **{fixed_key: fixed}):
            cases.setdefault((r["wire.pressure_MPa"], r["wire.speed_m_s"]), {})[r["grains.seed"]] = r
    return preston({k: list(v.values()) for k, v in cases.items()})


def default_rates(rows):
    """The default's rates at 0.1 MPa and 5 m/s from the stationary runs of
    docs/data/width_starts_summary.csv (both starts): rate / wire speed for the sine's
    maximum, the feed rate and v_eq, and Preston's k_p = v_eq / (p v_w)."""
    rs = [r for r in rows if r["stop_reason"] == "stationary_sawing"]
    p_pa, v_w = 0.1e6, 5.0
    out = ["| measure | mean ± 2 SE (seeds) | the estimate (docs/MODEL.md §11) |", "|---|---|---|"]
    for label, key in (("sawing rate (sine maximum) / wire speed", "sawing_rate_um_s"),
                       ("feed rate / wire speed", "feed_rate_um_s"),
                       ("v_eq / wire speed", "equivalent_feed_rate_um_s")):
        m, e = stats([float(r[key]) * 1e-6 / v_w for r in rs])
        out.append(f"| {label} | {m:.2g} ± {e:.1g} ({len(rs)}) | 1.7×10⁻⁷ |")
    m, e = stats([float(r["equivalent_feed_rate_um_s"]) * 1e-6 / (p_pa * v_w) for r in rs])
    out.append(f"| k_p = v_eq / (p v_w) [Pa⁻¹] | {m:.2g} ± {e:.1g} ({len(rs)}) | 1.7×10⁻¹² |")
    return out


def dt_full_stiffness():
    """The time step at full stiffness: three saved states of the default, each continued
    9 steps at stiffness 1 under four contact.dt_safety values (dt_full_stiffness_*.csv).
    The first step after the change is its transient: left out of the pooled means, but the
    impacts of the first two steps are the same impacts in every variant (the same grain on
    the same partition, its k-th event there, starting within 1 ns), so their peak forces
    are compared pair by pair against the smallest step's."""
    steps = read("dt_full_stiffness_steps.csv")
    events = read("dt_full_stiffness_events.csv")
    values = list(dict.fromkeys(r["contact.dt_safety"] for r in steps))
    ref = values[0]
    # The reference's impacts, keyed (seed, grain, partition, k).
    def impacts(dt):
        out, seen = {}, {}
        rows = [e for e in events if e["contact.dt_safety"] == dt
                and int(e["step"]) <= int(e["from_step"]) + 2]
        for e in sorted(rows, key=lambda e: float(e["start_time_s"])):
            key = (e["seed"], e["grain"], e["partition"])
            k = seen.get(key, 0)
            seen[key] = k + 1
            out[key + (k,)] = (float(e["start_time_s"]), float(e["max_force_mN"]))
        return out
    reference = impacts(ref)
    rng = np.random.default_rng(1)  # the bootstrap's resamples, fixed so the table is too
    table = [f"| dt_safety | dt [ps], mean of the seeds | events / step | grains' V0 / step [µm³] | event force "
             f"median / p90 [mN] | the same impacts: peak force against {ref}'s, median / p90 / "
             f"largest change |",
             "|---|---|---|---|---|---|"]
    for dt in values:
        pooled = [r for r in steps if r["contact.dt_safety"] == dt
                  and int(r["step"]) > int(r["from_step"]) + 1]
        evs = stats(column(pooled, "events"))
        v0 = stats(column(pooled, "removed_volume_um3"))
        # Forces per (seed, step) block, resampled as blocks (events of a step are not
        # independent of each other).
        blocks = {}
        for e in events:
            if e["contact.dt_safety"] == dt and int(e["step"]) > int(e["from_step"]) + 1:
                blocks.setdefault((e["seed"], e["step"]), []).append(float(e["max_force_mN"]))
        for r in pooled:
            blocks.setdefault((r["seed"], r["step"]), [])
        b = list(blocks.values())
        allf = np.concatenate([np.asarray(x) for x in b])
        boot = np.array([np.quantile(np.concatenate([b[i] for i in
                                                     rng.integers(0, len(b), len(b))]),
                                     [0.5, 0.9]) for _ in range(2000)])
        q = np.quantile(allf, [0.5, 0.9])
        se = 2 * boot.std(axis=0)
        ps = np.mean(column(pooled, "time_step_s")) * 1e12  # it differs with the finest grain
        if dt == ref:
            same = "–"
        else:
            x = impacts(dt)
            change = [abs(x[k][1] / f - 1) for k, (t, f) in reference.items()
                      if k in x and abs(x[k][0] - t) < 1e-9]
            c = np.asarray(change)
            same = (f"{np.median(c) * 100:.2g} % / {np.quantile(c, 0.9) * 100:.2g} % / "
                    f"{c.max() * 100:.3g} % ({len(c)} impacts)")
        table.append(f"| {dt} | {ps:.0f} | {fmt(*evs)} | {fmt(*v0)} | {fmt(q[0], se[0])} / "
                     f"{fmt(q[1], se[1])} | {same} |")
    return table


def study_runs(path):
    """A study file's runs (seeds x [[case]] entries x the [vary] grid), its base preset and
    its largest grain count (the [set], [vary] or [[case]] grains.count, else None)."""
    study = tomllib.loads(path.read_text())
    runs = len(study.get("seeds", [1])) * max(1, len(study.get("case", [])))
    for values in study.get("vary", {}).values():
        runs *= len(values)
    counts = [c["grains.count"] for c in study.get("case", []) if "grains.count" in c]
    counts += study.get("vary", {}).get("grains.count", [])
    if "grains.count" in study.get("set", {}):
        counts.append(study["set"]["grains.count"])
    length = study.get("set", {}).get("domain.length_mm")
    return runs, study.get("base", "quick"), counts, length


def run_costs():
    """What runs cost: the presets' measured seconds per process step (run_costs.csv) and,
    from them, each example study's runs and CPU hours at most (every run to its preset's
    400 steps; the cost a step taken as the preset's times the run's grains over the
    preset's: the contact work grows with the grains)."""
    rows = read("run_costs.csv")
    table = ["| preset | numerics | threads | grains | DEM steps a process step | CPU s a step "
             "| wall s a step | a 100-step case, wall | measured |",
             "|---|---|---|---|---|---|---|---|---|"]

    def span(seconds):
        h = seconds / 3600
        return f"{seconds / 60:.0f} min" if h < 1 else f"{h:.2g} h"
    def num(x):  # three significant digits, thousands apart by a space
        return f"{x:,.0f}".replace(",", " ") if x >= 100 else f"{x:.3g}"
    for r in rows:
        cpu, wall = float(r["cpu_s_per_step"]), float(r["wall_s_per_step"])
        table.append(f"| `{r['preset']}` | {r['numerics']} | {r['threads']} | "
                     f"{num(int(r['grains']))} | {num(int(r['dem_steps_per_step']))} | "
                     f"{num(cpu)} | {num(wall)} | {span(100 * wall)} | {r['measured']} |")
    one = {}  # each preset's first row with its own numerics: the CPU seconds a step
    for r in rows:
        if r["numerics"] == "the preset's":
            one.setdefault(r["preset"], r)
    table += ["", "| study (`examples/`) | preset | runs | grains a run | CPU hours at most |",
              "|---|---|---|---|---|"]
    for path in sorted((ROOT / "examples").glob("*.toml")):
        runs, base, counts, length = study_runs(path)
        base_row = one[base]
        grains0 = int(base_row["grains"])
        # Without a grain count of its own a run has the preset's, scaled with its L.
        counts = counts or [round(grains0 * (length or float(base_row["length_mm"])) /
                                  float(base_row["length_mm"]))]
        # The runs share the grain counts the study names equally.
        step_s = float(base_row["cpu_s_per_step"]) * float(np.mean(counts)) / grains0
        hours = runs * 400 * step_s / 3600
        lo, hi = num(min(counts)), num(max(counts))
        grains = lo if lo == hi else f"{lo}–{hi}"
        table.append(f"| `{path.name}` | `{base}` | {runs} | {grains} | {num(hours)} |")
    return table


def force_cells(forces, length):
    """The event force's median / p90 / largest [mN] and the largest over F_L = p d_w L at
    0.1 MPa, for a cell of LENGTH mm: two cells of a table."""
    f = np.asarray(forces, dtype=float)
    f_lap = 0.1e6 * 140e-6 * length * 1e-3 * 1e3  # [mN]
    q = np.quantile(f, [0.5, 0.9]) if len(f) else [float("nan")] * 2
    return f"{q[0]:.2f} / {q[1]:.2f} / {f.max():.1f} | {f.max() / f_lap:.1f}"


def force_scale_cells(steps, forces, length):
    """The cells of one row of the force-scale tables: events a step, events per front
    partition a step, the event force's median / p90 / largest, the largest over F_L (at
    0.1 MPa) and the grains' removal a step per mm of wire, from STEPS (steps.csv rows) and
    FORCES (the events' max_force_mN) of branches at one setting, the first step after the
    change left out."""
    front = 25  # ingot.front_partitions of every run here
    pooled = [r for r in steps if int(r["step"]) > int(r["from_step"]) + 1]
    f = [float(e["max_force_mN"]) for e in forces if int(e["step"]) > int(e["from_step"]) + 1]
    ev = stats(column(pooled, "events"))
    v0 = stats(column(pooled, "removed_volume_um3", 1 / length))
    return f"{fmt(*ev)} | {ev[0] / front:.2f} | {force_cells(f, length)} | {fmt(*v0)}"


def length_stiffness():
    """Event forces and removal against the cell length L and the contact stiffness, at
    0.1 MPa: saved states of the default (L = 0.1 mm, seeds 1-3) and of 0.3 mm runs with the
    thresholds scaled with L (seeds 1-2), each continued 9 steps at stiffness 0.04 and 1
    (dt_safety 0.2; length_stiffness_*.csv), the first step after the change left out."""
    steps = read("length_stiffness_steps.csv")
    events = groups(read("length_stiffness_events.csv"),
                    ["domain.length_mm", "contact.stiffness_scale"])
    table = ["| L [mm] | stiffness | seeds | dt [ps] | events / step | events per front "
             "partition / step | event force median / p90 / largest [mN] | largest / F_L | "
             "grains' V0 / step per mm of wire [µm³/mm] |",
             "|---|---|---|---|---|---|---|---|---|"]
    by = groups(steps, ["domain.length_mm", "contact.stiffness_scale"])
    for key in sorted(by, key=lambda k: (float(k[0]), float(k[1]))):
        rows, length, k = by[key], float(key[0]), key[1]
        dt = np.mean(column(rows, "time_step_s")) * 1e12
        table.append(f"| {length:g} | {k} | {len(set(r['base'] for r in rows))} | {dt:.0f} | "
                     f"{force_scale_cells(rows, events.get(key, []), length)} |")
    return table


def inertia_length():
    """The wire's inertia length L_m against the cell length: the default's saved states
    (L = 0.1 mm, seeds 1-3) continued 9 steps with wire.inertia_length_mm 0.3 and 1 at
    stiffness 0.04 and 1 (inertia_length_*.csv), beside the rows of the L table
    (length_stiffness_*.csv, L_m = L)."""
    keys = ["domain.length_mm", "wire.inertia_length_mm", "contact.stiffness_scale"]
    steps = read("inertia_length_steps.csv")
    events = read("inertia_length_events.csv")
    for r in read("length_stiffness_steps.csv"):
        steps.append(dict(r, **{"wire.inertia_length_mm": r["domain.length_mm"]}))
    for r in read("length_stiffness_events.csv"):
        events.append(dict(r, **{"wire.inertia_length_mm": r["domain.length_mm"]}))
    ev = groups(events, keys)
    table = ["| stiffness | L [mm] | L_m [mm] | seeds | events / step | events per front "
             "partition / step | event force median / p90 / largest [mN] | largest / F_L | "
             "grains' V0 / step per mm of wire [µm³/mm] |",
             "|---|---|---|---|---|---|---|---|---|"]
    by = groups(steps, keys)
    for key in sorted(by, key=lambda k: (float(k[2]), float(k[0]), float(k[1]))):
        rows, length = by[key], float(key[0])
        table.append(f"| {key[2]} | {length:g} | {float(key[1]):g} | "
                     f"{len(set(r['base'] for r in rows))} | "
                     f"{force_scale_cells(rows, ev.get(key, []), length)} |")
    return table


def landing(name, key, default):
    """One key against the landing of the wire: the default (0.1 MPa, narrow start) with KEY
    changed against the same seeds with the default's value DEFAULT (docs/data/NAME: their
    steps.csv rows, KEY and grains.seed in front): when the wire first closes in and lands
    over each whole run, and the runs side by side at the last step that all reached."""
    rows = read(name)
    runs = groups(rows, [key, "grains.seed"])
    last = min(max(int(r["step"]) for r in rs) for rs in runs.values())
    table = [f"| {key} | seed | steps run | first step with the wire "
             f"within 4 µm of the front | first step the wire carries load | steps it carries "
             f"load, of {last - WINDOW_STEPS + 1}–{last} | kerf width at step {last} [µm] | "
             f"feed at step {last} [µm] |", "|---|---|---|---|---|---|---|---|"]
    for (value, seed), rs in sorted(runs.items(),
                                    key=lambda kv: (float(kv[0][0]) == default, kv[0][1])):
        near = next((r["step"] for r in rs if float(r["wire_gap_um"]) < 4), "–")
        load = next((r["step"] for r in rs if float(r["wire_load_share"]) > 0), "–")
        run = len(rs)
        rs = [r for r in rs if int(r["step"]) <= last]
        bearing = sum(1 for r in rs[-WINDOW_STEPS:] if float(r["wire_load_share"]) > 0)
        end = rs[-1]
        table.append(f"| {value} | {seed} | {run} | {near} | {load} | {bearing} | "
                     f"{float(end['kerf_width_um']):.1f} | {float(end['feed_um']):.1f} |")
    return table


def footprint(path):
    """The footprint against the landing of the wire (docs/data/footprint_steps.csv and
    footprint_summary.csv: the default with removal.footprint_diameters = 1, 3 and 6 at
    0.1 MPa and 5 m/s, 3 and 6 at 0.7 MPa and at 20 m/s, seeds 1-3, and seed 2 at 0.5 MPa):
    how each run ended, and a figure of the wire's gap to the front against step at
    0.1 MPa and 5 m/s."""
    keys = ["removal.footprint_diameters", "wire.pressure_MPa", "wire.speed_m_s", "grains.seed"]
    steps = groups(read("footprint_steps.csv"), keys)
    fig, ax = plt.subplots(figsize=(6, 4))
    colours = {}
    for (fp, p_mpa, v_w, seed), rs in steps.items():
        if (p_mpa, v_w) != ("0.1", "5"):
            continue
        label = None if fp in colours else f"{fp} grain diameter{'' if fp == '1' else 's'}"
        c = colours.setdefault(fp, f"C{len(colours)}")
        ax.plot(column(rs, "step"), column(rs, "wire_gap_um"), color=c, lw=0.8, label=label)
    ax.set_ylim(bottom=0)
    save_step_plot(fig, ax, path, "quick, 0.1 MPa, 5 m/s, seeds 1-3: removal.footprint_diameters",
                   "wire-front gap [µm]")
    table = ["| removal.footprint_diameters | p [MPa] | v_w [m/s] | seed | how it ended | "
             "first step with the wire within 4 µm of the front | kerf width at the end [µm] | "
             "feed a step [µm] | sine max / feed rate | v_eq / feed rate |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    ends = read("footprint_summary.csv")
    order = lambda r: (float(r[keys[1]]), float(r[keys[2]]), r[keys[3]], float(r[keys[0]]))
    for r in sorted(ends, key=order):
        rs = steps[tuple(r[k] for k in keys)]
        near = next((x["step"] for x in rs if float(x["wire_gap_um"]) < 4), "–")
        how = (f"stationary at step {r['steps']}" if r["stop_reason"] == "stationary_sawing"
               else f"step {r['steps']}: wire on the ingot in {r['window_wire_bearing_steps']} "
                    f"of 30")
        ratio = lambda k: float(r[k]) / float(r["feed_rate_um_s"])
        table.append(f"| {r[keys[0]]} | {r[keys[1]]} | {r[keys[2]]} | {r[keys[3]]} | {how} | "
                     f"{near} | {float(r['kerf_width_um']):.1f} | "
                     f"{float(r['feed_um']) / int(r['steps']):.2f} | "
                     f"{ratio('sawing_rate_um_s'):.2f} | {ratio('equivalent_feed_rate_um_s'):.2f} |")
    return table


def first_steps():
    """The `paper` preset's first process steps beside the default's (first_steps_*.csv:
    steps 1-4 of a paper run from the start, seed 1, and of the default's carried runs,
    seeds 1-3, all at 0.1 MPa and 5 m/s): events, the event forces, the wire's gap and the
    removal, per step and per unit of wire and DEM time."""
    steps = read("first_steps_steps.csv")
    events = groups(read("first_steps_events.csv"), ["preset"])
    period_us = {"paper": 25.0, "quick": 5.0}  # process.period_us of the two presets
    front = 25  # ingot.front_partitions of both
    table = ["| preset | L [mm] | ΔT [µs] | runs | events / step | events per front partition "
             "/ step | events per µs and mm of wire | event force median / p90 / largest [mN] "
             "| largest / F_L | wire gap [µm] | grains' V0 / step per mm of wire [µm³/mm] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (preset,), rows in groups(steps, ["preset"]).items():
        length = float(rows[0]["domain.length_mm"])
        f = column(events.get((preset,), []), "max_force_mN")
        ev = stats(column(rows, "events"))
        v0 = stats(column(rows, "removed_volume_um3", 1 / length))
        gap = column(rows, "wire_gap_um")
        table.append(
            f"| `{preset}` | {length:g} | {period_us[preset]:g} | "
            f"{len(set(r['grains.seed'] for r in rows))} | {fmt(*ev)} | {ev[0] / front:.2f} | "
            f"{ev[0] / period_us[preset] / length:.1f} | {force_cells(f, length)} | "
            f"{min(gap):.1f}–{max(gap):.1f} | {fmt(*v0)} |")
    return table


def main(out):
    out.mkdir(parents=True, exist_ok=True)
    removal = "run removal [µm³/s]"
    per_01 = "run removal per 0.1 mm of wire [µm³/s]"
    tables = {}

    ps = read("pressure_speed_sweep.csv")
    tables["pressure"] = table_rows(ps, ["wire.pressure_MPa", "wire.speed_m_s"],
                                    ["p [MPa]", "v [m/s]"])
    plot(out / "pressure_removal.png", ps, "wire.pressure_MPa", "wire.speed_m_s", removal,
         "removal against pressure (quick, 3 seeds)")
    widths_plot(out / "pressure_widths.png", ps)

    ws = read("wire_speed_sweep.csv")
    tables["wire_speed"] = table_rows(ws, ["wire.speed_m_s", "wire.pressure_MPa"],
                                      ["v [m/s]", "p [MPa]"])
    plot(out / "wire_speed_removal.png", ws, "wire.pressure_MPa", "wire.speed_m_s", removal,
         "removal for three wire speeds (quick, 3 seeds)")

    gc = read("grain_count_sweep.csv")
    tables["grain_count"] = table_rows(gc, ["grains.count", "wire.pressure_MPa"],
                                       ["grains", "p [MPa]"])
    plot(out / "grain_count_removal.png", gc, "wire.pressure_MPa", "grains.count", removal,
         "removal for three grain counts (quick, 3 seeds)")

    # Grit in the 0.2 mm cell: all seeds of the four sweeps, the removal per 0.1 mm.
    grit = (read("grit_L02_sweep.csv") + read("grit_L02_p05_seeds4-6_sweep.csv", **{
        "wire.pressure_MPa": 0.5}) + read("grit_L02_p05_seeds7-12_sweep.csv", **{
            "wire.pressure_MPa": 0.5}) + read("grit_L02_p01_seeds4-9_sweep.csv", **{
                "wire.pressure_MPa": 0.1}))
    grit.sort(key=lambda r: (float(r["wire.pressure_MPa"]), r["grains.grit"]))
    tables["grit_L02"] = table_rows(grit, ["grains.grit", "wire.pressure_MPa"],
                                    ["grit", "p [MPa]"], scale=0.5)
    plot(out / "grit_removal.png", grit, "grains.grit", "wire.pressure_MPa", per_01,
         "removal per grit, L = 0.2 mm (quick, 5-12 seeds)", scale=0.5, xlabel="grit",
         categorical=True)
    g01 = read("grit_L01_sweep.csv")
    tables["grit_L01"] = table_rows(g01, ["grains.grit", "wire.pressure_MPa"],
                                    ["grit", "p [MPa]"])
    f400 = read("grit_F400_L03_sweep.csv")
    tables["grit_F400_L03"] = table_rows(f400, ["wire.pressure_MPa"], ["p [MPa]"], scale=1 / 3)

    sh = read("shape_sweep.csv")
    tables["shape"] = table_rows(sh, ["grains.shape", "wire.pressure_MPa"], ["shape", "p [MPa]"])
    plot(out / "shape_removal.png", sh, "grains.shape", "wire.pressure_MPa", removal,
         "removal per grain shape (quick, 3 seeds)", xlabel="shape", categorical=True)

    db = read("debris_sweep.csv")
    tables["debris"] = table_rows(db, ["grains.debris_volume_fraction", "wire.pressure_MPa"],
                                  ["debris fraction", "p [MPa]"])
    plot(out / "debris_removal.png", db, "wire.pressure_MPa", "grains.debris_volume_fraction",
         removal, "removal for three debris fractions (quick, 3 seeds)")

    # The stop rule's sixth condition on these runs: the sine's maximum and v_eq (the
    # grains' window removal over the mean kerf width times L) against the feed rate.
    grit_files = [("grit_L01_sweep.csv", 0.1), ("grit_L02_sweep.csv", 0.2),
                  ("grit_L02_p05_seeds4-6_sweep.csv", 0.2),
                  ("grit_L02_p05_seeds7-12_sweep.csv", 0.2),
                  ("grit_L02_p01_seeds4-9_sweep.csv", 0.2), ("grit_F400_L03_sweep.csv", 0.3)]
    rate_sets = [("`pressure_speed_sweep.csv`", [(ps, 0.1)]),
                 ("`wire_speed_sweep.csv`", [(ws, 0.1)]),
                 ("`grain_count_sweep.csv`", [(gc, 0.1)]),
                 ("`debris_sweep.csv`", [(db, 0.1)]),
                 ("`shape_sweep.csv`", [(sh, 0.1)]),
                 ("the grit studies (six files)", [(read(f), L) for f, L in grit_files])]
    rates = ["| data | runs | conditions 1–5 met | sine max / feed rate | v_eq / feed rate | "
             "all three within 1.25 |", "|---|---|---|---|---|---|"]
    for name, sets in rate_sets:
        sine, veq, runs, met = [], [], 0, 0
        meds_s, meds_v = [], []
        for rows, length_mm in sets:
            feed = np.asarray(column(rows, "feed_rate_um_s"))
            s_r = np.asarray(column(rows, "sawing_rate_um_s")) / feed
            v_r = (np.asarray(column(rows, "window_removal_rate_um3_s")) /
                   (np.asarray(column(rows, "mean_kerf_width_um")) * length_mm * 1000) / feed)
            sine += list(s_r)
            veq += list(v_r)
            meds_s.append(np.median(s_r))
            meds_v.append(np.median(v_r))
            runs += len(rows)
            met += sum(int(float(r["converged"])) for r in rows)
        sine, veq = np.asarray(sine), np.asarray(veq)
        agree = int(np.sum((sine >= 0.8) & (sine <= 1.25) & (veq >= 0.8) & (veq <= 1.25)))

        def g(x):  # two significant digits, without an exponent
            return f"{x:.0f}" if x >= 100 else f"{x:.2g}"

        def span(v, meds):
            m = (f"median {g(meds[0])}" if len(meds) == 1 else
                 f"medians {g(min(meds))}–{g(max(meds))}")
            return f"{g(v.min())}–{g(v.max())} ({m})"

        rates.append(f"| {name} | {runs} | {met} | {span(sine, meds_s)} | "
                     f"{span(veq, meds_v)} | {agree} |")
    tables["rates"] = rates

    # Preston's coefficient k_p = v / (p v_w) from the volume-equivalent feed rate v_eq, which
    # needs neither the fit nor the time scale s of the steps.
    preston = ["| p [MPa] | v_w [m/s] | seeds | v_eq [µm/s] | v_eq / v_w | k_p [Pa⁻¹] |",
               "|---|---|---|---|---|---|"]
    both = ps + [r for r in ws if r["wire.speed_m_s"] not in ("5", "5.0")]
    both.sort(key=lambda r: (float(r["wire.speed_m_s"]), float(r["wire.pressure_MPa"])))
    for (p_mpa, v_w), rs in groups(both, ["wire.pressure_MPa", "wire.speed_m_s"]).items():
        veq = [float(r["window_removal_rate_um3_s"]) / (float(r["mean_kerf_width_um"]) * 100.0)
               for r in rs]
        m, e = stats(veq)
        kp = [v * 1e-6 / (float(p_mpa) * 1e6 * float(v_w)) for v in veq]
        km, ke = stats(kp)
        preston.append(f"| {p_mpa} | {v_w} | {len(rs)} | {fmt(m, e)} | "
                       f"{m * 1e-6 / float(v_w):.2g} | {km:.2g} ± {ke:.1g} |")
    tables["preston"] = preston

    tables["width_starts"] = width_starts_plot(out / "width_starts_kerf_width.png")
    tables["default_rates"] = default_rates(read("width_starts_summary.csv"))
    tables["width_starts_front"] = width_starts_front(out / "width_starts_front.png")
    tables["pressure_widths"] = widths_against(
        out / "pressure_widths_kerf_width.png", "pressure_widths", "wire.pressure_MPa", "p [MPa]",
        "quick (carried contact geometry), 5 m/s, 3 seeds a pressure")
    tables["pressure_preston"] = pressure_preston()
    tables["speed_widths"] = widths_against(
        out / "speed_widths_kerf_width.png", "speed_widths", "wire.speed_m_s", "v_w [m/s]",
        "quick (carried contact geometry), 0.1 MPa, 5 and 20 m/s")
    tables["grit_widths"] = widths_against(
        out / "grit_widths_kerf_width.png", "grit_widths", "grains.grit", "grit",
        "quick (carried contact geometry), 0.1 MPa, 5 m/s, F800 and F400", order=["F800", "F400"])
    tables["shape_widths"] = widths_against(
        out / "shape_widths_kerf_width.png", "shape_widths", "grains.shape", "grain shape",
        "quick (carried contact geometry), 0.1 MPa, 5 m/s, normal and prolate grains",
        order=["normal", "prolate"])
    tables["footprint"] = footprint(out / "footprint_wire_gap.png")
    tables["footprint6_pressure"] = widths_against(
        out / "footprint6_pressure_kerf_width.png", "footprint6_pressure_widths",
        "wire.pressure_MPa", "p [MPa]", "quick, footprint 6 diameters, 5 m/s, 0.1 and 0.7 MPa")
    tables["footprint6_starts"] = widths_against(
        out / "footprint6_starts_kerf_width.png", "footprint6_starts_widths",
        "ingot.side_gap_ratio", "ingot.side_gap_ratio",
        "quick, footprint 6 diameters, 0.1 MPa, 5 m/s, two initial widths")
    tables["footprint6_preston"] = footprint6_preston()
    tables["footprint6_speed"] = widths_against(
        out / "footprint6_speed_kerf_width.png", "footprint6_speed_widths", "wire.speed_m_s",
        "v_w [m/s]", "quick, footprint 6 diameters, 0.1 MPa, 5 and 20 m/s")
    tables["dt_full_stiffness"] = dt_full_stiffness()
    tables["length_stiffness"] = length_stiffness()
    tables["first_steps"] = first_steps()
    tables["rate_memory"] = landing("rate_memory_steps.csv", "removal.rate_memory_steps", 30)
    tables["inertia_length"] = inertia_length()

    tables["run_costs"] = run_costs()

    text = []
    for name, lines in tables.items():
        text += [f"<!-- table {name} -->"] + lines + ["<!-- end table -->", ""]
    return "\n".join(text)


if __name__ == "__main__":
    if len(sys.argv) > 1:
        out_dir = pathlib.Path(sys.argv[1])
        (out_dir / "tables.md").write_text(main(out_dir))
    else:
        print(main(ROOT / "docs" / "images" / "validation"))
