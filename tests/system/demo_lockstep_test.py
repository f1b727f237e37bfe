#!/usr/bin/env python3
"""`vine demo --lockstep` as a user runs it: grows to the light of Fig. 19 (exit 0), writes
summary.json with the documented fields, plots, and an LCM log that LCM's own reader opens;
the same seed gives the same summary (determinism). Usage: demo_lockstep_test.py BUILD SOURCE"""
import json
import os
import re
import subprocess
import sys
import tempfile

import lcm


def run_demo(vine, source, out):
    r = subprocess.run([vine, "demo", "--lockstep", "--out", out,
                        "--scenario", os.path.join(source, "config/scenarios/fig19_grow_to_light.yaml"),
                        "--servo-config", os.path.join(source, "config/servo.yaml")],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def check_spin_estimators(source, summary, channels):
    """Every spin estimator runs beside the one in use (VINE_SPIN_ESTIMATES, one a servo step);
    the one in use measures as the loop's beta, and on Fig. 19 the default (bend-checked) is
    the best of the three (no worse than the better of Eq. 50 and model-aided)."""
    assert channels["VINE_SPIN_ESTIMATES"] == channels["VINE_SERVO_STATUS"], channels
    with open(os.path.join(source, "config/servo.yaml")) as f:
        in_use = re.search(r"^\s+estimator:\s*(\w+)", f.read(), re.M).group(1)
    loop = summary["loop"]
    by = loop["beta_rms_error_deg_by_estimator"]
    assert set(by) == {"eq50", "model_aided", "bend_checked"}, by
    assert by[in_use] == loop["beta_rms_error_deg"], (in_use, by, loop["beta_rms_error_deg"])
    assert in_use == "bend_checked", in_use
    assert by[in_use] <= min(by.values()), (in_use, by)


def main():
    build, source = sys.argv[1], sys.argv[2]
    vine = os.path.join(build, "bin", "vine")
    with tempfile.TemporaryDirectory() as tmp:
        a = run_demo(vine, source, os.path.join(tmp, "a"))
        assert all(t["reached"] for t in a["targets"]), a["targets"]
        assert a["targets"][0]["closest_approach_m"] < 0.05, a["targets"]
        assert a["calibration"]["ok"], a["calibration"]
        assert 0.0 < a["max_pressure_kpa"] <= 13.8, a["max_pressure_kpa"]
        for key in ("final_angular_error_deg", "final_pixel_error_px", "messages", "drops"):
            assert key in a, key
        assert all(v == 0 for v in a["drops"].values()), a["drops"]
        for plot in ("angular_error.png", "pressures.png", "tip_path.png"):
            assert os.path.getsize(os.path.join(tmp, "a", plot)) > 1000, plot
        channels = {}
        for event in lcm.EventLog(os.path.join(tmp, "a", "vine.lcmlog"), "r"):
            channels[event.channel] = channels.get(event.channel, 0) + 1
        assert channels["VINE_PRESSURE_CMD"] == a["messages"]["VINE_PRESSURE_CMD"], channels
        check_spin_estimators(source, a, channels)
        b = run_demo(vine, source, os.path.join(tmp, "b"))
        for key in ("targets", "final_angular_error_deg", "max_pressure_kpa", "messages"):
            assert a[key] == b[key], (key, a[key], b[key])
        print("ok:", a["targets"], "calibration", a["calibration_s"], "s, wall", a["wall_s"], "s")


if __name__ == "__main__":
    main()
