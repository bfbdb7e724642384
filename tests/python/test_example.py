"""docs/python_example.py, executed as a user runs it: the study, its table and its figure."""
import pathlib
import subprocess
import sys

import kerf

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "docs" / "python_example.py"


def test_the_worked_example_runs(tmp_path):
    out = tmp_path / "study"
    p = subprocess.run([sys.executable, EXAMPLE, out], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    figure = out / "python_example_rate.png"
    assert figure.is_file() and figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    study = kerf.Study.open(out)
    assert sorted(study.table["wire.pressure_MPa"]) == [0.1, 0.3]
    assert list(study.table["steps"]) == [4, 4]
    assert study.keys == ["wire.pressure_MPa"]
    # It printed the study's table.
    columns = ["wire.pressure_MPa", "sawing_rate_um_s", "kerf_width_um", "crack_width_um",
               "steps"]
    assert study.table[columns].to_string(index=False) in p.stdout
