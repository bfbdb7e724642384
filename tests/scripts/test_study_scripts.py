#!/usr/bin/env python3
"""scripts/reduced_studies.sh and scripts/user_guide_figures.sh with a stand-in kerf
executable that records its arguments and writes what a run would, so that what the
scripts do around the runs is checked without running a simulation."""
import json
import os
import pathlib
import subprocess
import tempfile
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIGURES = ("fig05_cross_section", "fig06_kerf_width", "fig07_partition_rates",
           "fig09_normal_forces")

# The stand-in: appends its arguments to $KERF_STUB_LOG; `run ... --out DIR` writes
# DIR/figures/*.png and DIR/summary.json as a finished run does.
STUB = r"""#!/usr/bin/env bash
echo "$*" >> "$KERF_STUB_LOG"
if [ "$1" = run ]; then
  while [ $# -gt 0 ]; do [ "$1" = --out ] && out="$2"; shift; done
  mkdir -p "$out/figures"
  for f in %s; do echo png > "$out/figures/$f.png"; done
  echo '{"name": "quick", "stop_reason": "stationary_sawing", "steps": 272}' > "$out/summary.json"
fi
""" % " ".join(FIGURES)


class StudyScripts(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)
        (self.dir / "build" / "app").mkdir(parents=True)
        kerf = self.dir / "build" / "app" / "kerf"
        kerf.write_text(STUB)
        kerf.chmod(0o755)
        self.log = self.dir / "calls.log"
        self.env = dict(os.environ, KERF_STUB_LOG=str(self.log))

    def tearDown(self):
        self.tmp.cleanup()

    def calls(self):
        return self.log.read_text().splitlines() if self.log.exists() else []

    def test_reduced_studies_runs_each_named_example_as_a_sweep(self):
        subprocess.run(["bash", str(ROOT / "scripts" / "reduced_studies.sh"),
                        str(self.dir / "build"), "shape", "debris"], env=self.env, check=True,
                       capture_output=True)
        calls = self.calls()
        self.assertEqual(len(calls), 2)
        for call, name in zip(calls, ("shape", "debris")):
            self.assertTrue(call.startswith(f"sweep {ROOT}/examples/{name}_reduced.toml "
                                            f"--out {ROOT}/out/studies/{name} --jobs "), call)
            self.assertTrue(call.endswith("--threads 1 --quiet"), call)

    def test_reduced_studies_default_names_are_examples(self):
        subprocess.run(["bash", str(ROOT / "scripts" / "reduced_studies.sh"),
                        str(self.dir / "build")], env=self.env, check=True, capture_output=True)
        calls = self.calls()
        self.assertGreaterEqual(len(calls), 5)
        for call in calls:
            study = pathlib.Path(call.split()[1])
            self.assertTrue(study.is_file(), f"{study} is not in examples/")

    def test_user_guide_figures_runs_copies_and_then_reuses_the_run(self):
        run, docs = self.dir / "run", self.dir / "docs"
        script = ["bash", str(ROOT / "scripts" / "user_guide_figures.sh"),
                  str(self.dir / "build"), str(run), str(docs)]
        out = subprocess.run(script, env=self.env, check=True, capture_output=True,
                             text=True).stdout
        self.assertEqual(self.calls(), [f"run --out {run} --threads 1 --quiet", f"report {run}"])
        for f in FIGURES:
            self.assertTrue((docs / "images" / "user-guide" / f"{f}.png").is_file(), f)
        summary = json.loads((docs / "data" / "default_run_summary.json").read_text())
        self.assertEqual(summary["steps"], 272)
        self.assertIn("  steps = 272", out)
        # A finished run is used as it is: no second run, only the redraw.
        subprocess.run(script, env=self.env, check=True, capture_output=True)
        self.assertEqual(self.calls()[2:], [f"report {run}"])
        # An unfinished one (a checkpoint, no summary) is resumed.
        (run / "summary.json").unlink()
        (run / "checkpoint.kerf").write_text("")
        subprocess.run(script, env=self.env, check=True, capture_output=True)
        self.assertEqual(self.calls()[3], f"run --resume --out {run} --threads 1 --quiet")

    def test_user_guide_figures_without_a_build_is_exit_2(self):
        r = subprocess.run(["bash", str(ROOT / "scripts" / "user_guide_figures.sh"),
                            str(self.dir / "nobuild"), str(self.dir / "run"),
                            str(self.dir / "docs")], env=self.env, capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no kerf executable", r.stderr)
        self.assertFalse((self.dir / "docs").exists())


if __name__ == "__main__":
    unittest.main()
