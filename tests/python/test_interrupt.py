"""Ctrl-C (SIGINT) during kerf.run: the run stops with its checkpoint saved, and
run.resume() finishes it to the state and files of a run that was not interrupted."""
import os
import signal
import subprocess
import sys
import textwrap

from conftest import assert_same_run, short

import kerf

STEPS = 6  # the signal comes in step 2 (after step 1's line); the run has 4 more to go


def test_sigint_leaves_a_checkpoint_that_resume_finishes(tmp_path):
    interrupted = tmp_path / "interrupted"
    # A Python process running kerf.run, told to stop (SIGINT, as Ctrl-C) once its first step
    # is written: the signal arrives while the core runs with the GIL released.
    script = textwrap.dedent(f"""
        import sys, kerf
        cfg = kerf.config(preset="tiny", **{short(STEPS)!r})
        try:
            kerf.run(cfg, out={str(interrupted)!r}, threads=1, figures=False,
                     progress=lambda p: print(p["step"], flush=True))
        except KeyboardInterrupt as e:
            print("interrupted", e.run.dir, flush=True)
            sys.exit(130)
    """)
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                             env=os.environ)
    assert child.stdout.readline().strip() == "1"
    child.send_signal(signal.SIGINT)
    out = child.stdout.read()
    assert child.wait() == 130, out
    assert out.splitlines()[-1] == f"interrupted {interrupted}"

    run = kerf.Run.open(interrupted)
    assert (run.dir / "checkpoint.kerf").is_file()
    assert not run.finished
    stopped_at = len(run.steps)
    assert 1 <= stopped_at < STEPS
    run.resume(threads=1, progress=False, figures=False)
    assert run.finished

    whole = kerf.run(kerf.config(preset="tiny", **short(STEPS)),
                     out=tmp_path / "whole", threads=1, progress=False, figures=False)
    assert_same_run(run, whole)


def test_sigint_after_a_run_is_python_s_again(tmp_path):
    """The run's handlers are removed when it returns: Ctrl-C then raises
    KeyboardInterrupt in Python as before."""
    kerf.run(kerf.config(preset="tiny", **short(2)), out=tmp_path / "r",
             threads=1, progress=False, figures=False)
    try:
        os.kill(os.getpid(), signal.SIGINT)
        signal.pthread_sigmask(signal.SIG_BLOCK, [])  # a point where Python runs handlers
        raised = False
    except KeyboardInterrupt:
        raised = True
    assert raised
