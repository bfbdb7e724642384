#!/usr/bin/env python3
"""scripts/sawing_state_table.py on a synthetic sweep of three runs whose answers are known
by hand: two seeds of one case and one of another."""
import json
import pathlib
import subprocess
import sys
import tempfile
import unittest

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "sawing_state_table.py"


def write_case(cases, name, *, stop, bearing, max_force_mN, kerf, crack, removal, window,
               rate, stretch, window_forces):
    """A finished run of 40 steps with a 30-step window; lapping force 2 mN; the profile's
    first block has two partitions of 1 um, the last one has them at 1 and STRETCH um."""
    run = cases / name
    run.mkdir(parents=True)
    (run / "steps.csv").write_text("step\n" + "".join(f"{s}\n" for s in range(1, 41)))
    (run / "summary.json").write_text(json.dumps({
        "lapping_force_N": 2e-3, "pressure_MPa": 0.1, "wire_speed_m_s": 5.0, "steps": 40,
        "stop_reason": stop, "window_wire_bearing_steps": bearing,
        "window_wire_contact_steps": bearing, "window_wire_load_share": 0.25,
        "window_wire_removal_share": 0.5, "max_event_force_mN": max_force_mN,
        "window_removal_rate_um3_s": window, "run_removal_rate_um3_s": removal,
        "sawing_rate_um_s": rate, "feed_rate_um_s": rate, "kerf_width_um": kerf,
        "crack_width_um": crack, "window_events": 60, "window_steps": 30,
        "wall_time_s": 100.0}))
    (run / "profile.csv").write_text(
        "step,vertex,x_um,y_um\n1,0,0,0\n1,1,1,0\n1,2,2,0\n"
        f"40,0,0,0\n40,1,1,0\n40,2,{1 + stretch},0\n")
    # Events of step 10 lie before the window (steps 11-40) and must not count.
    (run / "events.csv").write_text(
        "step,max_force_mN\n10,99\n" + "".join(f"20,{f}\n" for f in window_forces))


def cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


class SawingStateTable(unittest.TestCase):
    def test_rows_means_and_counts(self):
        with tempfile.TemporaryDirectory() as d:
            cases = pathlib.Path(d) / "sweep" / "cases"
            common = dict(removal=100.0, stretch=1.5)
            write_case(cases, "c000-wire.pressure_MPa=0.1-s1", stop="stationary_sawing",
                       bearing=0, max_force_mN=4.0, kerf=190.0, crack=191.0, window=80.0,
                       rate=0.02, window_forces=[1.0, 2.0, 3.0], **common)
            write_case(cases, "c000-wire.pressure_MPa=0.1-s2", stop="max_steps", bearing=5,
                       max_force_mN=8.0, kerf=194.0, crack=197.0, window=40.0, rate=0.04,
                       window_forces=[4.0, 5.0], **common)
            write_case(cases, "c001-wire.pressure_MPa=0.5-s1", stop="stationary_sawing",
                       bearing=1, max_force_mN=2.0, kerf=200.0, crack=200.0, window=100.0,
                       rate=0.1, window_forces=[6.0], removal=100.0, stretch=2.5)
            # A case still running (no summary.json) is left out.
            (cases / "c002-wire.pressure_MPa=0.7-s1").mkdir()
            out = subprocess.run([sys.executable, str(SCRIPT), str(cases.parent)],
                                 capture_output=True, text=True, check=True).stdout
        rows = [cells(l) for l in out.splitlines() if l.startswith("| ")]
        runs, means = rows[1:4], rows[5:7]
        self.assertEqual(runs[0][:6], ["wire.pressure_MPa=0.1", "0.1", "5", "1", "40",
                                       "stationary_sawing"])
        self.assertEqual(runs[1][6], "5 / 5")
        # max event force / F_L: 4 / 2, 8 / 2; the longest partition 1.5 / 1; window / run
        # removal 80 / 100.
        self.assertEqual([r[9] for r in runs], ["2.00", "4.00", "1.00"])
        self.assertEqual([r[10] for r in runs], ["1.50", "1.50", "2.50"])
        self.assertEqual(runs[0][11], "0.80")
        self.assertEqual(len(runs), 3)
        # Case 0.1 MPa: 2 seeds, kerf 192 +- 2 stdev / sqrt 2 = 2 * 2.83 / 1.41 = 4; the
        # crack margin (1, 3): 2 +- 2; 1 of 2 stationary; 60 / 30 events a step; the window's
        # forces pooled 1..5: median 3, inclusive 90th percentile 4.6, largest 5 (step 10's
        # 99 is before the window).
        self.assertEqual(means[0][:2], ["wire.pressure_MPa=0.1", "2"])
        self.assertEqual(means[0][6], "192 ± 4")
        self.assertEqual(means[0][7], "2 ± 2")
        self.assertEqual(means[0][8], "1 of 2")
        self.assertEqual(means[0][9], "2.00")
        self.assertEqual(means[0][10], "3.00 / 4.60 / 5.00")
        # One seed has no interval; one force has no percentiles.
        self.assertEqual(means[1][6], "200 ± nan")
        self.assertEqual(means[1][10], "–")
        last = out.strip().splitlines()[-1]
        self.assertEqual(last, "cases x seeds: 3; wire resting in <= 3 of 30: 2; max event "
                               "force <= 3 F_L: 2; no partition > 2x its length: 2; window "
                               "removal >= half the run's: 2; stationary sawing: 2")


if __name__ == "__main__":
    unittest.main()
