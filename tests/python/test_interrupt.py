"""Ctrl-C (SIGINT) during kerf.run: the run stops with its checkpoint saved, and
run.resume() finishes it to the state and files of a run that was not interrupted."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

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


def test_a_run_releases_the_gil_and_gives_ctrl_c_back(tmp_path):
    """While the core runs, other Python threads run (the GIL is released); once the run
    returns, its signal handlers are gone: Ctrl-C raises KeyboardInterrupt as before."""
    done, count = threading.Event(), [0]

    def spin():
        while not done.is_set():
            count[0] += 1
            time.sleep(0)

    spinner = threading.Thread(target=spin)
    spinner.start()
    before = count[0]
    kerf.run(kerf.config(preset="tiny", **short(2)), out=tmp_path / "r", threads=1,
             progress=False, figures=False)
    during = count[0] - before
    done.set()
    spinner.join()
    # Holding the GIL through the run, the thread could not have counted between the two
    # reads above but for a switch or two; a run of two steps lasts far more than the 100
    # iterations asked here (each a sleep(0): microseconds; 6500 in one measured run).
    assert during > 100
    try:
        os.kill(os.getpid(), signal.SIGINT)
        signal.pthread_sigmask(signal.SIG_BLOCK, [])  # a point where Python runs handlers
        raised = False
    except KeyboardInterrupt:
        raised = True
    assert raised
