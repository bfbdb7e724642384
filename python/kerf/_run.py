"""kerf.run, kerf.Run: one simulation, run through `kerf run`'s driver, and its files."""
import json
import os
import threading
from pathlib import Path

from . import _core
from ._config import Config
from ._dirs import existing_directory

# One run at a time in a process: a run sets process-wide state (the OpenMP team, the
# SIGINT/SIGTERM handlers); a second thread's run waits for the first.
_ONE_RUN = threading.Lock()


def _progress_args(progress):
    """(quiet, callback) of progress=True (the CLI's lines on stderr), False or a callable."""
    if callable(progress):
        return True, progress
    return not progress, None


def _drive(config, out, threads, progress, figures, resume):
    file, preset, sets = "", "", []
    if isinstance(config, Config):
        file, preset, sets = config.file or "", config.preset or "", config.sets
    elif config is not None:
        file = os.fspath(config)  # a TOML file, as `kerf run FILE`
    quiet, callback = _progress_args(progress)
    with _ONE_RUN:
        code, directory = _core.run(file, preset, sets,
                                    os.fspath(out) if out is not None else "", int(threads or 0),
                                    resume, quiet, figures, callback)
    result = Run(directory)
    if code == _core.exit_interrupted:
        error = KeyboardInterrupt(
            f"kerf run interrupted; the checkpoint is saved in {directory}: continue with "
            f"kerf.Run.open({directory!r}).resume()")
        error.run = result
        raise error
    if code == _core.exit_failed:
        raise RuntimeError(f"kerf run failed (the message above); the files so far are in "
                           f"{directory}")
    return result


def run(config=None, out=None, threads=None, progress=True, figures=True):
    """`kerf run`: simulate until the kerf is stationary (or process.max_steps).

    config: a kerf.Config, a TOML file, or None (the preset 'quick'); out: the run
    directory (default out/<name>-<time>, as the CLI's); threads: fixed OpenMP threads
    (default: follow the free cores); progress: True (the CLI's progress lines on stderr),
    False, or a callable given a dict after each step (step, max_steps, kerf_width_um, ...);
    figures: draw figures/ as the CLI does. Returns the Run. Bad input raises ValueError with
    the CLI's message and writes nothing; Ctrl-C stops the run with its checkpoint saved and
    raises KeyboardInterrupt (its .run is the Run, to resume()).
    """
    return _drive(config, out, threads, progress, figures, resume=False)


class Run:
    """A run directory: summary (dict), config, tables as DataFrames, state_hash."""

    def __init__(self, directory):
        self.dir = Path(directory)

    @classmethod
    def open(cls, directory):
        """An existing run directory (kerf run's --out); FileNotFoundError if it is none."""
        return cls(existing_directory(directory, "steps.csv", "run",
                                      "has no steps.csv (not a kerf run directory)"))

    def __repr__(self):
        return f"<kerf.Run {str(self.dir)!r}>"

    def resume(self, threads=None, progress=True, figures=True):
        """`kerf run --resume --out DIR`: continues from the checkpoint; returns this Run."""
        _drive(None, self.dir, threads, progress, figures, resume=True)
        return self

    @property
    def summary(self):
        """summary.json as a dict (its "stop_reason" is "running" until the run ends)."""
        with open(self.dir / "summary.json") as f:
            return json.load(f)

    @property
    def finished(self):
        try:
            return self.summary["stop_reason"] != "running"
        except (OSError, KeyError, ValueError):
            return False

    @property
    def config(self):
        """The run's config.toml as a kerf.Config."""
        return Config(self.dir / "config.toml")

    @property
    def state_hash(self):
        """The checkpoint's state (grain positions, orientations, momenta, velocities) hashed
        as `kerf bench` hashes it: equal hashes, equal bits."""
        return _core.state_hash(os.fspath(self.dir))

    def table(self, name):
        """DIR/NAME.csv as a DataFrame; the column names carry the units (kerf_width_um)."""
        import pandas as pd

        return pd.read_csv(self.dir / f"{name}.csv")

    steps = property(lambda self: self.table("steps"), doc="steps.csv: one row a process step")
    partitions = property(lambda self: self.table("partitions"),
                          doc="partitions.csv: one row a step and partition")
    events = property(lambda self: self.table("events"), doc="events.csv: one row an event")
    profile = property(lambda self: self.table("profile"), doc="profile.csv: the ingot's profile")
