#!/usr/bin/env python3
"""scripts/front_grains.py on a synthetic run: a semicircular profile of radius 80 um about
the wire's centre, a wire of radius 70 um (a 64-gon), and three square grains at known
angles, so that every gap is 10 um and the counts are known by hand."""
import math
import pathlib
import subprocess
import sys
import tempfile
import unittest

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "front_grains.py"


def vtp(points, polys, cell_arrays):
    pts = " ".join(f"{x} {y} 0" for x, y in points)
    conn, offs, n = [], [], 0
    for p in polys:
        conn += p
        n += len(p)
        offs.append(n)
    cells = "".join(f'<DataArray type="Float64" Name="{k}" format="ascii">'
                    f'{" ".join(str(v) for v in vals)}</DataArray>'
                    for k, vals in cell_arrays.items())
    return ('<?xml version="1.0"?><VTKFile type="PolyData" version="0.1"><PolyData>'
            f'<Piece NumberOfPoints="{len(points)}" NumberOfPolys="{len(polys)}">'
            f'<CellData>{cells}</CellData>'
            f'<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">{pts}'
            '</DataArray></Points><Polys>'
            f'<DataArray type="Int64" Name="connectivity" format="ascii">'
            f'{" ".join(map(str, conn))}</DataArray>'
            f'<DataArray type="Int64" Name="offsets" format="ascii">'
            f'{" ".join(map(str, offs))}</DataArray></Polys></Piece></PolyData></VTKFile>')


class FrontGrains(unittest.TestCase):
    def test_gaps_and_counts(self):
        with tempfile.TemporaryDirectory() as d:
            run = pathlib.Path(d)
            (run / "vtk").mkdir()
            # The profile: 1441 vertices on the circle of 80 um from 0 to 180 degrees (the
            # chords' sag, 80 (1 - cos(pi/2880)), is 5e-5 um: below the printed 0.1).
            lines = ["step,vertex,x_um,y_um"]
            for k in range(1441):
                a = math.pi * (1 - k / 1440)
                lines.append(f"20,{k},{80 * math.cos(a)},{80 * math.sin(a)}")
            (run / "profile.csv").write_text("\n".join(lines) + "\n")
            # The wire: a 64-gon of radius 70 um about (0, 0), as one polygon.
            wire = [(70 * math.cos(2 * math.pi * k / 64), 70 * math.sin(2 * math.pi * k / 64))
                    for k in range(64)]
            (run / "vtk" / "wire_00020.vtp").write_text(
                vtp(wire, [list(range(64))], {"velocity_m_s": [0]}))
            # Grains: a 2 um square centred at radius 75 um and 60, 100 and -30 degrees; each
            # grain is two polygons (the same square twice), so the mean of its corners is
            # its centre.
            pts, polys, ids = [], [], []
            for gid, deg in enumerate((60.0, 100.0, -30.0)):
                cx, cy = 75 * math.cos(math.radians(deg)), 75 * math.sin(math.radians(deg))
                base = len(pts)
                pts += [(cx - 1, cy - 1), (cx + 1, cy - 1), (cx + 1, cy + 1), (cx - 1, cy + 1)]
                for _ in range(2):
                    polys.append([base, base + 1, base + 2, base + 3])
                    ids.append(gid)
            (run / "vtk" / "grains_00020.vtp").write_text(vtp(pts, polys, {"id": ids}))
            out = subprocess.run([sys.executable, str(SCRIPT), str(run), "20"],
                                 capture_output=True, text=True, check=True).stdout
            missing = subprocess.run([sys.executable, str(SCRIPT), str(run), "40"],
                                     capture_output=True, text=True)
            table = subprocess.run([sys.executable, str(SCRIPT), "--csv", "--bins", "2", str(run),
                                    "20"], capture_output=True, text=True, check=True).stdout
        rows = out.splitlines()
        self.assertEqual(len(rows), 3, out)
        cells = [c.strip() for c in rows[2].strip("|").split("|")]
        self.assertEqual(cells[0], "20")
        # The 64-gon's vertices lie on 70 um, so the wire's radius is 70 and every gap 10.0.
        self.assertEqual([c.split(":")[0].strip() for c in cells[1:]], ["10.0"] * 10)
        # 60 degrees is in the first bin (54-61.2), 100 in the seventh (97.2-104.4); the
        # grain at -30 degrees is outside every bin.
        counts = [int(c.split(":")[1]) for c in cells[1:]]
        self.assertEqual(counts, [1, 0, 0, 0, 0, 0, 1, 0, 0, 0])
        # The same as CSV, two bins of 36 degrees: the 60-degree grain in the first, the
        # 100-degree one in the second.
        self.assertEqual(table.splitlines(), ["step,bin,from_deg,to_deg,gap_um,grains",
                                              "20,0,54,90,10.0000,1", "20,1,90,126,10.0000,1"])
        # A step without VTK output: a clear message and exit code 1.
        self.assertEqual(missing.returncode, 1)
        self.assertIn("VTK step", missing.stderr)


if __name__ == "__main__":
    unittest.main()
