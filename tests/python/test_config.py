"""kerf.config, kerf.grains and kerf.Run.open against the command line: the same values,
the same messages for bad input, nothing written."""
import numpy as np
import pytest
from conftest import cli_error, kerf_cli

import kerf


def test_version_is_the_cli_version():
    code, out, _ = kerf_cli("--version")
    assert code == 0
    assert out.strip() == f"kerf {kerf.__version__}"


def test_config_is_what_kerf_config_prints():
    cfg = kerf.config(preset="tiny", **{"wire.pressure_MPa": 0.3, "grains.grit": "F600"})
    code, out, _ = kerf_cli("config", "--preset", "tiny", "--set", "wire.pressure_MPa=0.3",
                            "--set", "grains.grit=F600")
    assert code == 0
    assert str(cfg) == out
    assert cfg["wire.pressure_MPa"] == 0.3
    assert cfg["grains.grit"] == "F600"
    assert cfg.unit("wire.pressure_MPa") == "MPa"
    table = cfg.table
    assert list(table["key"]) == list(cfg)  # every key, in kerf config's order
    assert table.set_index("key").loc["wire.pressure_MPa", "value"] == 0.3


def test_bad_key_raises_the_cli_message_with_the_nearest_key(tmp_path):
    with pytest.raises(ValueError) as e:
        kerf.config(preset="tiny", **{"wire.presure_MPa": 0.3})
    assert str(e.value) == cli_error("config", "--preset", "tiny", "--set",
                                     "wire.presure_MPa=0.3")
    assert "wire.presure_MPa" in str(e.value) and "wire.pressure_MPa" in str(e.value)
    # kerf.run of a file with the bad key: the same message as kerf run's, no directory.
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "tiny"\n[wire]\npresure_MPa = 0.3\n')
    with pytest.raises(ValueError) as e:
        kerf.run(bad, out=tmp_path / "run", progress=False)
    assert str(e.value) == cli_error("run", bad, "--out", tmp_path / "cli")
    assert "wire.pressure_MPa" in str(e.value)
    assert not (tmp_path / "run").exists() and not (tmp_path / "cli").exists()


def test_bad_value_raises_the_cli_message(tmp_path):
    with pytest.raises(ValueError) as e:
        kerf.config(preset="tiny", **{"wire.pressure_MPa": -1.0})
    assert str(e.value) == cli_error("config", "--preset", "tiny", "--set",
                                     "wire.pressure_MPa=-1.0")
    cfg = kerf.config(preset="tiny")
    with pytest.raises(ValueError) as e:
        kerf.run(cfg.set(**{"process.max_steps": 0}), out=tmp_path / "run", progress=False)
    assert str(e.value) == cli_error("run", "--preset", "tiny", "--set", "process.max_steps=0",
                                     "--out", tmp_path / "cli")
    assert not (tmp_path / "run").exists() and not (tmp_path / "cli").exists()


def test_missing_run_directory_raises_the_cli_message(tmp_path):
    missing = tmp_path / "no-such-run"
    with pytest.raises(FileNotFoundError) as e:
        kerf.Run.open(missing)
    assert f"report: {e.value}" == cli_error("report", missing)
    with pytest.raises(ValueError) as e:
        kerf.Run(missing).resume(progress=False)
    assert str(e.value) == cli_error("run", "--resume", "--out", missing)
    assert not missing.exists()


def test_grains_are_kerf_grains(tmp_path):
    g = kerf.grains(grit="F800", shape="mixture", count=30, seed=7)
    code, _, err = kerf_cli("grains", "--grit", "F800", "--shape", "mixture", "--count", 30,
                            "--seed", 7, "--out", tmp_path)
    assert code == 0, err
    import pandas as pd

    cli = pd.read_csv(tmp_path / "grains.csv")
    assert list(g.table.columns) == list(cli.columns)
    assert (g.table["shape"] == cli["shape"]).all()
    assert (g.table[["id", "faces", "vertices"]] == cli[["id", "faces", "vertices"]]).all().all()
    # grains.csv rounds to 6 significant digits: agreement to half a unit in the 6th.
    for col in ["d_eq_um", "volume_um3", "circumradius_um", "aspect_ratio"]:
        np.testing.assert_allclose(g.table[col], cli[col], rtol=5e-6)
    assert [len(v) for v in g.vertices] == list(g.table["vertices"])
    # The vertices are centred on the centroid: the farthest is the circumradius.
    far = [np.linalg.norm(v, axis=1).max() for v in g.vertices]
    np.testing.assert_allclose(far, g.table["circumradius_um"], rtol=1e-12)  # the same vertices; a norm rounds to an ulp or two
    with pytest.raises(ValueError, match="grains.grit.*F800"):
        kerf.grains(grit="F8000")


def test_bad_study_raises_the_cli_message(tmp_path):
    study = tmp_path / "bad_study.toml"
    study.write_text('base = "tiny"\n[vary]\n"wire.presure_MPa" = [0.1, 0.3]\n')
    with pytest.raises(ValueError) as e:
        kerf.sweep(study, out=tmp_path / "py")
    assert str(e.value) == cli_error("sweep", study, "--out", tmp_path / "cli")
    assert "wire.pressure_MPa" in str(e.value)
    assert not (tmp_path / "py").exists() and not (tmp_path / "cli").exists()
    with pytest.raises(FileNotFoundError, match="not a sweep directory"):
        kerf.Study.open(tmp_path / "py")
