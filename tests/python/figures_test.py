#!/usr/bin/env python3
"""The one plotting path as a user meets it: `vine plot LOG --out DIR` writes each figure's
data (NAME.json) and vine_tools.figures draws NAME.png and NAME.pdf from it; the error plots
shade the calibration period (no error drawn through it) and mark where the tip passed the
target (on a log written here, where it does); series carry legend labels, not colours named in titles; every figure has a title
that fits and units on its axes (vine_tools.figures --check, which finds a missing unit, a
missing title and a title too wide for its panel); the camera view is drawn over its frame, a PNG
beside its data, in image axes, and a lost frame is named; two views of one quantity share a
colour bar; a bad data file is refused.
Usage: figures_test.py BUILD SOURCE"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.abspath(sys.argv[2]), "python"))
from vine_tools import figures  # noqa: E402

import lcm  # noqa: E402

BUILD, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
sys.path.insert(0, os.path.join(BUILD, "lcmtypes", "python"))
from vine_lcm import servo_status_t, sim_truth_t  # noqa: E402
VINE = os.path.join(BUILD, "bin", "vine")
LOG = os.path.join(SOURCE, "data", "logs", "fig19_grow_to_light.lcmlog")
PYTHON = os.path.join(SOURCE, ".venv", "bin", "python")
FIGURES = ("angular_error", "pixel_error", "pressures", "beta", "tip_path", "camera_view")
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
        for name in FIGURES:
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
        # Fig. 19's log: the tip closes on the light to 1.6 cm and growth ends there, so it
        # never passes it and nothing is marked.
        panel = self.spec("angular_error")["panels"][0]
        self.assertEqual([s for s in panel["series"] if s["kind"] == "vline"], [])
        # A run whose tip closes to 2 cm 2 s into the log and then grows past the target: one mark
        # there, naming the target and the closest approach.
        with tempfile.TemporaryDirectory() as tmp:
            log_path = os.path.join(tmp, "passing.lcmlog")
            log = lcm.EventLog(log_path, "w", overwrite=True)
            for k in range(60):
                t_us = 1_000_000 + k * 100_000
                truth = sim_truth_t()
                truth.utime, truth.alpha, truth.target_index = t_us, 0.5, 0
                truth.target_distance_m = 0.02 + 0.01 * abs(k - 20)
                log.write_event(t_us, "VINE_SIM_TRUTH", truth.encode())
                status = servo_status_t()
                status.utime, status.state = t_us, servo_status_t.STATE_SERVOING
                status.angular_error_deg = 5.0 + abs(k - 20)
                status.designations_received, status.waypoint_lists_received, status.target_id = 1, 0, 0
                log.write_event(t_us, "VINE_SERVO_STATUS", status.encode())
            log.close()
            r = subprocess.run([VINE, "plot", log_path, "--out", tmp], capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, (r.stdout, r.stderr))
            with open(os.path.join(tmp, "angular_error.json")) as f:
                panel = json.load(f)["panels"][0]
        marks = [s for s in panel["series"] if s["kind"] == "vline"]
        self.assertEqual(len(marks), 1, marks)
        self.assertIn("tip passed target 0 (closest 2.0 cm)", marks[0]["label"])
        self.assertAlmostEqual(marks[0]["x"][0], 2.0, delta=0.05)  # seconds from the log's start

    def test_legends_not_colours_in_titles(self):
        for name in FIGURES:
            spec = self.spec(name)
            for panel in spec["panels"]:
                title = (spec.get("title", "") + " " + panel["title"]).lower()
                self.assertFalse(any(w in title.split() for w in COLOUR_WORDS), (name, title))
        labels = [s["label"] for s in self.spec("pressures")["panels"][0]["series"] if s["kind"] == "line"]
        self.assertEqual(len(labels), 6)
        self.assertIn("sPAM 1 measured", labels)

    def test_every_figure_has_a_title_that_fits_and_units(self):
        paths = [os.path.join(self.tmp.name, n + ".json") for n in FIGURES]
        r = subprocess.run([PYTHON, "-m", "vine_tools.figures", "--check", *paths], capture_output=True, text=True,
                           timeout=120, env=dict(os.environ, PYTHONPATH=os.path.join(SOURCE, "python")))
        self.assertEqual((r.returncode, r.stdout), (0, ""), r.stderr)
        self.assertEqual(self.spec("beta")["panels"][0]["y_label"], "beta [deg]")   # as the report's spin figure

    def test_the_check_finds_what_a_reader_would_miss(self):
        spec = self.spec("angular_error")
        self.assertEqual(figures.problems(spec), [])
        panel = spec["panels"][0]
        panel["y_label"], panel["title"] = "angular error", ""
        found = figures.problems(spec)
        self.assertIn("no title (figure or every panel)", found)
        self.assertTrue(any("y axis 'angular error' has no unit" in p for p in found), found)
        panel["x_ticks"], panel["x_label"] = [[1, "a"]], "cause"   # a categorical axis needs no unit
        panel["y_label"] = "number of runs"                      # a count needs none either
        self.assertEqual(figures.problems(spec), ["no title (figure or every panel)"])

    def test_a_long_title_is_set_smaller_then_wrapped_to_fit_its_panel(self):
        spec = self.spec("tip_path")
        spec["panels"][0]["title"] = "a panel title far too long for half of this figure " * 3
        path = os.path.join(self.tmp.name, "long_title.json")
        with open(path, "w") as f:
            json.dump(spec, f)
        self.assertEqual(figures.check(path), [])
        figure, drawn = figures._figure_of(spec)
        self.assertIn("\n", drawn[0].title.get_text())
        drawn[0].title.set_text(spec["panels"][0]["title"])   # as drawn without fitting: found
        self.assertEqual(len(figures._overflowing_titles(figure, drawn)), 1)
        figures.plt.close(figure)

    def test_the_camera_view_is_drawn_over_its_frame_beside_the_data(self):
        spec = self.spec("camera_view")
        panel = spec["panels"][0]
        self.assertTrue(panel["image_axes"])
        self.assertEqual((panel["x_label"], panel["y_label"]), ("u [px]", "v [px]"))
        # A frame as the C++ side writes it (a plain PNG beside the JSON), drawn under the track.
        frame = figures.np.zeros((48, 64, 3))
        frame[:, 32:] = 1.0   # the right half white
        figures.plt.imsave(os.path.join(self.tmp.name, "frame.png"), frame)
        panel["series"].insert(0, {"kind": "image", "file": "frame.png", "x": [-0.5, 63.5], "y": [-0.5, 47.5],
                                   "label": ""})
        panel["x_range"], panel["y_range"] = [-0.5, 63.5], [-0.5, 47.5]
        path = os.path.join(self.tmp.name, "view_with_frame.json")
        with open(path, "w") as f:
            json.dump(spec, f)
        self.assertEqual(figures.check(path), [])
        figure, drawn = figures._figure_of(spec, self.tmp.name)
        ax = drawn[0]
        self.assertEqual(ax.get_ylim(), (47.5, -0.5))   # v downwards, as the camera sees
        self.assertEqual(ax.get_images()[0].get_extent(), [-0.5, 63.5, 47.5, -0.5])
        self.assertEqual(ax.get_images()[0].get_array()[0, 40, 0], 1.0)
        figures.plt.close(figure)
        os.remove(os.path.join(self.tmp.name, "frame.png"))   # the picture lost: named, nothing drawn
        self.assertEqual(figures.check(path), [f"image 'frame.png' is not in {self.tmp.name}"])
        r = subprocess.run([PYTHON, "-m", "vine_tools.figures", path], capture_output=True, text=True, timeout=120,
                           env=dict(os.environ, PYTHONPATH=os.path.join(SOURCE, "python")))
        self.assertEqual(r.returncode, 2)
        self.assertIn("frame.png", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp.name, "view_with_frame.png")))

    def test_two_views_of_one_quantity_share_one_colour_bar(self):
        def view(col, vmax):
            points = {"kind": "coloured_points", "x": [0.0, 1.0], "y": [0.0, 1.0], "values": [0.2, 1.5],
                      "label": "error [deg]", "vmin": 0.0, "vmax": vmax, "size": 3.0, "colourbar_group": "error"}
            return {"row": 0, "col": col, "title": f"view {col}", "x_label": "z [m]", "y_label": "x [m]",
                    "series": [points]}
        spec = {"rows": 1, "cols": 2, "title": "two views", "panels": [view(0, 1.0), view(1, 1.0)]}
        self.assertEqual(figures.problems(spec), [])
        figure, drawn = figures._figure_of(spec)
        bars = [ax for ax in figure.axes if ax not in drawn]
        self.assertEqual(len(bars), 1)                                  # one bar for both views
        self.assertIs(drawn[1].vine_colourbar.ax, bars[0])              # beside the group's last panel
        self.assertFalse(hasattr(drawn[0], "vine_colourbar"))
        self.assertEqual(drawn[1].vine_colourbar.extend, "max")         # 1.5 beyond its end
        figures.plt.close(figure)
        spec["panels"][1]["series"][0]["vmax"] = 2.0                    # one bar cannot show two scales
        self.assertEqual(len(figures.problems(spec)), 1)
        self.assertIn("colour bar group 'error' mixes", figures.problems(spec)[0])

    def test_a_colour_bar_shows_values_beyond_its_range(self):
        values = figures._values([0.5, 1.5, None])
        self.assertEqual(figures._extend(values, 0.0, 1.0), "max")
        self.assertEqual(figures._extend(values, 0.6, 2.0), "min")
        self.assertEqual(figures._extend(values, 0.0, 2.0), "neither")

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
