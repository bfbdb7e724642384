"""kerf.run against kerf run with the same config: the same state, summary and tables."""
import signal

from conftest import assert_same_run, cli_sets, kerf_cli, short

import kerf


STEPS = 4


def test_run_is_kerf_run(tmp_path):
    cfg = kerf.config(preset="tiny", **short(STEPS))
    seen = []
    run = kerf.run(cfg, out=tmp_path / "py", threads=1, progress=seen.append, figures=False)
    code, _, err = kerf_cli("run", "--preset", "tiny", *cli_sets(short(STEPS)), "--out",
                            tmp_path / "cli", "--threads", 1, "--quiet")
    assert code == 0, err
    cli = kerf.Run.open(tmp_path / "cli")
    assert_same_run(run, cli)
    # The tables are the run's CSV files, units in the column names.
    steps = run.steps
    assert list(steps["step"]) == list(range(1, STEPS + 1))
    assert {"kerf_width_um", "feed_um", "wire_gap_um"} <= set(steps.columns)
    assert len(run.partitions) > 0 and "step" in run.events.columns and len(run.profile) > 0
    # progress: one call a step, after it was written.
    assert [p["step"] for p in seen] == list(range(1, STEPS + 1))
    assert [p["kerf_width_um"] for p in seen] == list(steps["kerf_width_um"])
    assert run.finished and run.summary["steps"] == STEPS
    assert run.config["process.max_steps"] == STEPS
    # Python's own Ctrl-C handler is back once the run is over.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
