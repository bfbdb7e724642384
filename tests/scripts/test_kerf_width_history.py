#!/usr/bin/env python3
"""scripts/kerf_width_history.py on a synthetic steps.csv whose answer is known by hand."""
import pathlib
import subprocess
import sys
import tempfile
import unittest

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "kerf_width_history.py"


class KerfWidthHistory(unittest.TestCase):
    def test_window_widening_and_feed(self):
        with tempfile.TemporaryDirectory() as d:
            run = pathlib.Path(d) / "run"
            run.mkdir()
            # 40 steps: the width grows by 0.05 um a step from 160.05 um, the feed by 1 um
            # a step, a constant 9 um gap, the wire carrying a tenth of the load.
            lines = ["step,kerf_width_um,feed_um,wire_gap_um,wire_load_share"]
            for s in range(1, 41):
                lines.append(f"{s},{160 + 0.05 * s},{1.0 * s},9,0.1")
            (run / "steps.csv").write_text("\n".join(lines) + "\n")
            out = subprocess.run([sys.executable, str(SCRIPT), "--every", "20", str(run)],
                                 capture_output=True, text=True, check=True).stdout
        rows = out.splitlines()[2:]  # below the header and its separator
        self.assertEqual(len(rows), 2, out)  # steps 20 and 40
        cells = [c.strip() for c in rows[1].strip("|").split("|")]
        self.assertEqual(cells[1], "40")
        self.assertEqual(cells[2], "162.00")  # 160 + 0.05 * 40
        # Window of steps 11-40: widening 0.05 * 29 = 1.45 um over 30 steps (0.048 a
        # step), feed 40 - 10 = 30 um (1 a step), ratio 1.45 / 30 = 0.048.
        self.assertEqual(cells[6], "0.048")
        self.assertEqual(cells[7], "1.000")
        self.assertEqual(cells[8], "0.048")
        # Step 20: only 20 steps so far, the window is steps 1-20: widening 0.95 um over
        # 20 um of feed, 0.0475 (printed to 3 decimals: within 0.0006, half a unit of the
        # last digit and the binary round-off of 0.0475).
        first = [c.strip() for c in rows[0].strip("|").split("|")]
        self.assertAlmostEqual(float(first[8]), 0.0475, delta=6e-4)

    def test_missing_run_directory_is_exit_2(self):
        r = subprocess.run([sys.executable, str(SCRIPT), "/nonexistent/run"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("/nonexistent/run", r.stderr)


if __name__ == "__main__":
    unittest.main()
