"""kerf.sweep, kerf.Study: a parameter study run by `kerf sweep`, and its tables."""
import os
import re
import signal
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

from ._dirs import existing_directory
from ._config import toml_value
from ._run import Run


def executable():
    """The kerf executable of this build (kerf/bin/kerf); $KERF_EXECUTABLE overrides it."""
    return os.environ.get("KERF_EXECUTABLE") or str(Path(__file__).parent / "bin" / "kerf")


def study_toml(study):
    """A study given as a dict ({"base": ..., "seeds": [...], "set": {...}, "vary": {...},
    "case": [{...}], "plot": {...}}) as the TOML of a study file."""
    top, tables, cases = [], [], []
    for key, value in study.items():
        if key == "case":
            for case in value:
                cases.append("[[case]]\n" + "".join(
                    f"{toml_value(k)} = {toml_value(v, k)}\n" for k, v in case.items()))
        elif isinstance(value, dict):
            tables.append(f"[{key}]\n" + "".join(
                f"{toml_value(k)} = {toml_value(v, k)}\n" for k, v in value.items()))
        else:
            top.append(f"{key} = {toml_value(value, key)}\n")
    return "".join(top) + "".join(t + "\n" for t in tables + cases)


def _kerf_sweep(study_file, out, jobs, threads, progress):
    args = [executable(), "sweep", os.fspath(study_file), "--jobs", str(jobs)]
    if out is not None:
        args += ["--out", os.fspath(out)]
    if threads:
        args += ["--threads", str(threads)]
    if not progress:
        args.append("--quiet")
    # Its lines go on to this process's stdout; the last ones make the exception's message.
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    try:
        for line in proc.stdout:
            lines.append(line)
            if progress or line.startswith("kerf"):  # failures are shown in any case
                sys.stdout.write(line)
        code = proc.wait()
    except KeyboardInterrupt:  # the cases keep their checkpoints, as under the CLI
        proc.send_signal(signal.SIGINT)
        proc.wait()
        raise
    message = "".join(lines[-20:]).strip()
    if code == 2:
        raise ValueError(re.sub(r"^kerf: error: ", "", message, flags=re.M))
    if code == 130:
        raise KeyboardInterrupt(message)
    if code != 0:
        raise RuntimeError(message)


def sweep(study, out=None, jobs=1, threads=None, progress=True):
    """`kerf sweep STUDY --out DIR --jobs N`: runs (or resumes) a study; returns the Study.

    study: a study file, or a dict of one (its `base`, a preset or a config file, relative
    to the current directory; "name", if given, names the study as a file's stem does);
    out: the sweep directory (default out/<study name>, as the CLI's); threads: OpenMP threads per case (--threads); progress: kerf
    sweep's lines (a line a finished case) on stdout, or only its failures. Each case is a
    `kerf run` of this build, so a case's files are the CLI's. A bad study file raises
    ValueError with the CLI's message; nothing is written.
    """
    if isinstance(study, dict):
        study = dict(study)
        name = study.pop("name", "study")  # the file's stem names a study
        base = study.get("base")
        if isinstance(base, str) and base.endswith(".toml"):
            study["base"] = os.path.abspath(base)
        with tempfile.TemporaryDirectory() as tmp:
            file = Path(tmp) / f"{name}.toml"
            file.write_text(study_toml(study))
            _kerf_sweep(file, out, jobs, threads, progress)
    else:
        name = Path(study).stem
        _kerf_sweep(study, out, jobs, threads, progress)
    return Study.open(out if out is not None else Path("out") / name)  # kerf sweep's default


_UNITS = [("_um3_s", "um^3/s"), ("_um_s", "um/s"), ("_m_s", "m/s"), ("_um3", "um^3"),
          ("_MPa", "MPa"), ("_mN", "mN"), ("_um", "um"), ("_mm", "mm"), ("_us", "us"),
          ("_N", "N"), ("_s", "s")]


def label(column):
    """An axis label from a column name whose suffix is its unit: "kerf_width_um" ->
    "kerf width [um]", "wire.pressure_MPa" -> "wire pressure [MPa]"."""
    for suffix, unit in _UNITS:
        if column.endswith(suffix):
            return f"{column[:-len(suffix)].replace('_', ' ').replace('.', ' ')} [{unit}]"
    return column.replace("_", " ").replace(".", " ")


class Study:
    """A sweep directory: table (sweep.csv), means (sweep_mean.csv), the cases' runs."""

    def __init__(self, directory):
        self.dir = Path(directory)

    @classmethod
    def open(cls, directory):
        """An existing sweep directory; FileNotFoundError if it has no sweep.csv."""
        return cls(existing_directory(
            directory, "sweep.csv", "sweep",
            "has no sweep.csv (not a kerf sweep directory, or no case done)"))

    def __repr__(self):
        return f"<kerf.Study {str(self.dir)!r}>"

    @property
    def study(self):
        """The study as run (study.toml) as a dict."""
        with open(self.dir / "study.toml", "rb") as f:
            return tomllib.load(f)

    @property
    def table(self):
        """sweep.csv: one row a finished case (case, id, seed, the varied keys, results)."""
        import pandas as pd

        return pd.read_csv(self.dir / "sweep.csv")

    @property
    def means(self):
        """sweep_mean.csv: one row a parameter point, <result>_mean and <result>_std."""
        import pandas as pd

        return pd.read_csv(self.dir / "sweep_mean.csv")

    @property
    def keys(self):
        """The varied keys (the columns between id and n_seeds of sweep_mean.csv)."""
        cols = list(self.means.columns)
        return cols[cols.index("id") + 1:cols.index("n_seeds")]

    def runs(self):
        """{case id: Run} of the finished cases."""
        return {i: Run(self.dir / "cases" / i) for i in self.table["id"]}

    def plot(self, result="rate_per_wire_speed", x=None, curves=None, ax=None):
        """`result`'s mean against `x`, one curve per value of `curves`, error bars of one
        standard deviation over the seeds (the paper's figures); x and curves default to
        the study's [plot] (else its first and second varied keys). Returns the Axes."""
        import matplotlib.pyplot as plt

        plot = self.study.get("plot", {})
        keys = self.keys
        x = x or plot.get("x") or keys[0]
        if curves is None:
            curves = plot.get("curves") or next((k for k in keys if k != x), None)
        if ax is None:
            ax = plt.figure(figsize=(5, 3.6)).add_subplot()
        means = self.means
        groups = means.groupby(curves, sort=True) if curves else [(None, means)]
        for value, rows in groups:
            rows = rows.sort_values(x)
            ax.errorbar(rows[x], rows[result + "_mean"], yerr=rows[result + "_std"].fillna(0.0),
                        marker="o", capsize=3,
                        label=None if curves is None else f"{label(curves)} = {value}")
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(result))
        if curves:
            ax.legend(fontsize="small")
        ax.grid(alpha=0.3)
        return ax
