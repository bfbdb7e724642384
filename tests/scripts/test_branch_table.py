#!/usr/bin/env python3
"""scripts/branch_table.py on two synthetic branch runs whose answers are known by hand."""
import json
import pathlib
import subprocess
import sys
import tempfile
import unittest

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "branch_table.py"


def write_run(run, dt_s, events, v0, forces, load_share):
    """Steps 1..len(events): events and grains' V0 per step as given, the wire's removal
    a tenth of V0, the feed 0.5 um a step; events.csv holds (step, force) pairs."""
    run.mkdir()
    (run / "summary.json").write_text(json.dumps({"time_step_s": dt_s}))
    lines = ["step,events,removed_volume_um3,wire_removed_volume_um3,wire_load_share,feed_um"]
    for s, (e, v) in enumerate(zip(events, v0), start=1):
        lines.append(f"{s},{e},{v},{v / 10},{load_share},{0.5 * s}")
    (run / "steps.csv").write_text("\n".join(lines) + "\n")
    (run / "events.csv").write_text(
        "step,max_force_mN\n" + "".join(f"{s},{f}\n" for s, f in forces))


def cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


class BranchTable(unittest.TestCase):
    def test_per_run_rows_and_ratios(self):
        with tempfile.TemporaryDirectory() as d:
            base, branch = pathlib.Path(d) / "base", pathlib.Path(d) / "stiff"
            # Steps 1-4 are before the branch: their huge values must not count.
            write_run(base, 2.85e-10, [99] * 4 + [2, 4] * 3, [9.0] * 4 + [0.1] * 6,
                      [(2, 100.0)] + [(s, float(s - 4)) for s in range(5, 10)], 0.2)
            write_run(branch, 5.7e-11, [99] * 4 + [4, 8] * 3, [9.0] * 4 + [0.3] * 6,
                      [(3, 100.0), (5, 10.0), (6, 20.0)], 0.4)
            out = subprocess.run([sys.executable, str(SCRIPT), "4", f"soft={base}",
                                  f"stiff={branch}"], capture_output=True, text=True,
                                 check=True).stdout
        lines = [l for l in out.splitlines() if l.startswith("|")]
        soft, stiff = cells(lines[2]), cells(lines[3])
        # variant, run, steps, dt_ps, events/step, f_median, f_p90, f_max, V0, wire V,
        # wire share, feed per step
        self.assertEqual(soft[:4], ["soft", "base", "6", "285"])
        self.assertEqual(soft[4], "3")  # (2 + 4) / 2
        # Forces 1..5 after step 4, nearest rank: the median is the 3rd, the p90 the 5th.
        self.assertEqual(soft[5:8], ["3", "5", "5"])
        self.assertEqual(soft[8:12], ["0.1", "0.01", "0.2", "0.5"])
        self.assertEqual(stiff[3:5], ["57", "6"])
        self.assertEqual(stiff[5:8], ["20", "20", "20"])  # of 10 and 20, rank int(0.5 + 0.5)
        # The pooled table: ratios to the first label, events 6 / 3 = 2, V0 0.3 / 0.1 = 3;
        # the base's events alternate 2, 4: 2 SE = 2 * stdev / sqrt(6) = 2 * 1.095 / 2.449.
        pooled_soft, pooled_stiff = cells(lines[4 + 2]), cells(lines[4 + 3])
        self.assertEqual(pooled_soft[:3], ["soft", "1", "6"])
        self.assertEqual(pooled_soft[3], "3 +- 0.89")
        self.assertEqual(pooled_stiff[4].split(" +- ")[0], "2")
        self.assertEqual(pooled_stiff[6].split(" +- ")[0], "3")
        # The ratio's error by propagation: 2 * sqrt(2 (0.89 / 3)^2) with 0.89 and 1.79
        # the two 2-SE of the events (6 alternates 4, 8: twice the base's spread).
        self.assertAlmostEqual(float(pooled_stiff[4].split(" +- ")[1]), 2 * 2 ** 0.5 * 0.8944 / 3,
                               delta=0.01)  # printed to 2 significant digits

    def test_own_start_step_after_the_at_sign(self):
        with tempfile.TemporaryDirectory() as d:
            run = pathlib.Path(d) / "seed2"
            write_run(run, 1e-10, list(range(1, 11)), [1.0] * 10, [], 0.0)
            out = subprocess.run([sys.executable, str(SCRIPT), "4", f"a={run}@8"],
                                 capture_output=True, text=True, check=True).stdout
        row = cells([l for l in out.splitlines() if l.startswith("|")][2])
        self.assertEqual(row[2:5], ["2", "100", "9.5"])  # steps 9 and 10: events 9, 10

    def test_no_step_after_the_branch_is_an_error(self):
        with tempfile.TemporaryDirectory() as d:
            run = pathlib.Path(d) / "short"
            write_run(run, 1e-10, [1, 2], [1.0, 1.0], [], 0.0)
            r = subprocess.run([sys.executable, str(SCRIPT), "5", f"a={run}"],
                               capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("no step after 5", r.stderr)


if __name__ == "__main__":
    unittest.main()
