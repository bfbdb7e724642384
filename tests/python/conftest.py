"""Shared by the tests of the Python module: the kerf executable of the same build and a
helper that runs it. ctest sets PYTHONPATH to <build>/python and KERF_CLI to the kerf
executable."""
import csv
import os
import subprocess

KERF = os.environ.get("KERF_CLI", "kerf")


def kerf_cli(*args, cwd=None):
    """Runs the kerf command line; returns (exit code, stdout, stderr)."""
    p = subprocess.run([KERF, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


def cli_error(*args):
    """The message of a kerf command that must fail on bad input (exit 2), without the
    "kerf: error: " in front."""
    code, _, err = kerf_cli(*args)
    assert code == 2, err
    prefix = "kerf: error: "
    assert err.startswith(prefix), err
    return err[len(prefix):].strip()


# A run's tables and config, which two runs of one config write alike but for wall time.
RUN_FILES = ["config.toml", "steps.csv", "partitions.csv", "events.csv", "profile.csv",
             "forces.csv", "grains_start.csv", "grains_end.csv"]


def _cells(path):
    """A file's text, and for a CSV file its cells as written, wall-time columns left out."""
    if path.suffix != ".csv":
        return path.read_text()
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    keep = [i for i, name in enumerate(rows[0]) if "wall" not in name]
    return [[r[i] for i in keep] for r in rows]


def assert_same_run(a, b):
    """Two run directories hold the same state (state_hash of the checkpoint), the same
    summary and the same tables, digit for digit, all but wall time."""
    assert a.state_hash == b.state_hash
    assert without_wall_time(a.summary) == without_wall_time(b.summary)
    for name in RUN_FILES:
        assert _cells(a.dir / name) == _cells(b.dir / name), name


def without_wall_time(summary):
    """summary.json without the fields that measure wall time (the only ones that differ
    between two runs of one config)."""
    return {k: v for k, v in summary.items() if "wall" not in k and "per_s" not in k}


def short(steps):
    """The keys of a run of `steps` process steps of the preset tiny (its evaluation window
    must fit in the run): short enough for the suite."""
    return {"process.max_steps": steps, "process.window_steps": min(2, steps)}


def cli_sets(keys):
    """The same keys as kerf's --set options."""
    return [a for k, v in keys.items() for a in ("--set", f"{k}={v}")]
