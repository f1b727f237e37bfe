#!/usr/bin/env python3
"""The one plotting path as a user meets it: `vine plot LOG --out DIR` writes each figure's
data (NAME.json) and vine_tools.figures draws NAME.png and NAME.pdf from it; the error plots
shade the calibration period (no error drawn through it) and mark where the tip passed the
target; series carry legend labels, not colours named in titles; a bad data file is refused.
Usage: figures_test.py BUILD SOURCE"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

BUILD, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
VINE = os.path.join(BUILD, "bin", "vine")
LOG = os.path.join(SOURCE, "data", "logs", "fig19_grow_to_light.lcmlog")
COLOUR_WORDS = ("blue", "green", "red", "purple", "black", "grey", "dark", "light")


class FiguresTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        r = subprocess.run([VINE, "plot", LOG, "--out", cls.tmp.name], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, (r.stdout, r.stderr)
        cls.written = json.loads(r.stdout)["plots"]

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def spec(self, name):
        with open(os.path.join(self.tmp.name, name + ".json")) as f:
            return json.load(f)

    def test_every_figure_has_its_data_png_and_pdf(self):
        for name in ("angular_error", "pixel_error", "pressures", "beta", "tip_path"):
            for ext, magic in (("png", b"\x89PNG"), ("pdf", b"%PDF")):
                with open(os.path.join(self.tmp.name, f"{name}.{ext}"), "rb") as f:
                    self.assertEqual(f.read(4), magic, (name, ext))
            self.spec(name)

    def test_calibration_is_shaded_not_drawn_as_zero(self):
        panel = self.spec("angular_error")["panels"][0]
        spans = [s for s in panel["series"] if s["kind"] == "span"]
        self.assertEqual(len(spans), 1)
        self.assertIn("calibrating", spans[0]["label"])
        start, end = spans[0]["x"]
        self.assertLess(start, 0.1)
        self.assertAlmostEqual(end, 17.1, delta=0.3)   # the 17.1 s start-up calibration (data/logs/README.md)
        error = next(s for s in panel["series"] if s["kind"] == "line")
        during = [y for x, y in zip(error["x"], error["y"]) if start <= x <= end]
        self.assertTrue(during and all(y is None for y in during), "no error value inside the calibration period")

    def test_the_tip_passing_the_target_is_marked(self):
        panel = self.spec("angular_error")["panels"][0]
        marks = [s for s in panel["series"] if s["kind"] == "vline"]
        self.assertEqual(len(marks), 1, marks)
        self.assertIn("tip passed target", marks[0]["label"])
        # After the mark the target falls behind the tip: the error grows past anything in the
        # last second before it (Fig. 19's log: about 0.3 deg before, 6.1 deg after).
        error = next(s for s in panel["series"] if s["kind"] == "line")
        mark = marks[0]["x"][0]
        points = [(x, y) for x, y in zip(error["x"], error["y"]) if y is not None]
        before = [y for x, y in points if mark - 1.0 < x <= mark]
        after = [y for x, y in points if x > mark]
        self.assertGreater(max(after), 3 * max(before) + 1.0)

    def test_legends_not_colours_in_titles(self):
        for name in ("angular_error", "pixel_error", "pressures", "beta", "tip_path"):
            spec = self.spec(name)
            for panel in spec["panels"]:
                title = (spec.get("title", "") + " " + panel["title"]).lower()
                self.assertFalse(any(w in title.split() for w in COLOUR_WORDS), (name, title))
        labels = [s["label"] for s in self.spec("pressures")["panels"][0]["series"] if s["kind"] == "line"]
        self.assertEqual(len(labels), 6)
        self.assertIn("sPAM 1 measured", labels)

    def test_a_bad_data_file_is_refused(self):
        bad = os.path.join(self.tmp.name, "bad.json")
        with open(bad, "w") as f:
            json.dump({"rows": 1, "cols": 1, "panels": [{"row": 0, "col": 0, "series": [{"kind": "pie"}]}]}, f)
        r = subprocess.run([os.path.join(SOURCE, ".venv", "bin", "python"), "-m", "vine_tools.figures", bad],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 2)
        self.assertIn("unknown series kind 'pie'", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp.name, "bad.png")))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
