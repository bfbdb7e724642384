# %% [markdown]
# # A two-pressure study of `tiny` from Python
#
# The kerf module runs the study (`kerf sweep` underneath: each case is a `kerf run`),
# reads its tables as pandas DataFrames and draws the paper-style figure. Run it as a
# script (`/usr/bin/python3 docs/python_example.py [OUT_DIR]`) or cell by cell in Jupyter
# or VS Code. `tiny` is the test preset: a few steps of a 0.05 mm cell, not a converged
# result; for one, start from `quick` and raise `process.max_steps`.

# %%
import sys

import matplotlib

matplotlib.use("Agg")  # files, no window (drop this line in a notebook)

import kerf  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "out/python_example"
print("kerf", kerf.__version__)

# %% [markdown]
# The study: the preset `tiny`, 4 process steps (the last 2 evaluated), the lapping
# pressure at 0.1 and 0.3 MPa, one seed. A dict has the keys of a study file
# (docs/USER-GUIDE.md, section 6); a file's path does as well.

# %%
study = kerf.sweep(
    {
        "base": "tiny",
        "seeds": [1],
        "set": {"process.max_steps": 4, "process.window_steps": 2},
        "vary": {"wire.pressure_MPa": [0.1, 0.3]},
    },
    out=out,
    jobs=2,
)

# %% [markdown]
# The table: one row a case, the results of its `summary.json`, units in the column names.

# %%
columns = ["wire.pressure_MPa", "sawing_rate_um_s", "kerf_width_um", "crack_width_um", "steps"]
table = study.table[columns]
print(table.to_string(index=False))

# %% [markdown]
# One case's own tables: the kerf width step by step.

# %%
run = study.runs()[study.table["id"].iloc[-1]]
print(run.steps[["step", "kerf_width_um", "feed_um"]].to_string(index=False))

# %% [markdown]
# The figure: the sawing rate against the pressure (error bars: one standard deviation
# over the seeds, none with one seed).

# %%
ax = study.plot("sawing_rate_um_s")
ax.set_title("tiny, 4 steps")
ax.figure.savefig(f"{out}/python_example_rate.png", dpi=120, bbox_inches="tight")
print(f"{out}/python_example_rate.png")
