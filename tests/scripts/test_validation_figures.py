#!/usr/bin/env python3
"""scripts/validation_figures.py draws every figure of docs/VALIDATION.md from docs/data/,
and the documents quote every table it computes exactly (so the numbers follow the data)."""
import pathlib
import re
import subprocess
import tempfile
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "validation_figures.py"
DOC = ROOT / "docs" / "VALIDATION.md"
GUIDE = ROOT / "docs" / "USER-GUIDE.md"
README = ROOT / "README.md"


class ValidationFigures(unittest.TestCase):
    def test_figures_and_tables(self):
        with tempfile.TemporaryDirectory() as d:
            subprocess.run(["/usr/bin/python3", str(SCRIPT), d], check=True)
            out = pathlib.Path(d)
            doc = DOC.read_text()
            # Every figure the document shows is one the script draws, and is not empty.
            shown = re.findall(r"\]\(images/validation/([^)]+\.png)\)", doc)
            self.assertTrue(shown, "VALIDATION.md shows no figure of images/validation/")
            for name in shown:
                png = out / name
                self.assertTrue(png.is_file(), f"{name} is not drawn by the script")
                self.assertEqual(png.read_bytes()[:8], b"\x89PNG\r\n\x1a\n", name)
            # Every table the script computes stands in the document between its markers.
            tables = re.findall(r"(<!-- table (\S+) -->\n.*?<!-- end table -->)",
                                (out / "tables.md").read_text(), re.S)
            self.assertGreater(len(tables), 5)
            docs = doc + GUIDE.read_text() + README.read_text()
            for block, name in tables:
                self.assertIn(block, docs, f"table {name} differs from scripts/validation_figures.py's")


if __name__ == "__main__":
    unittest.main()
