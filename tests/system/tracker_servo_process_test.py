#!/usr/bin/env python3
"""vine-tracker on an image sequence (rendered by vine_sim_frames from the fig. 19 scenario)
feeding vine-servo over udpm, inside a private network namespace: the tracker publishes one
feature per frame stamped with the frame's utime (spaced by the frame period), the servo
(model Jacobian: the frames cannot answer calibration strokes) takes the test's designation
and sends commands within the pressure limits that answer those frames; both exit 0.
Usage: tracker_servo_process_test.py BUILD_DIR SOURCE_DIR"""
import csv
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from netns import import_lcm_types, run_test_in_netns  # noqa: E402

URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608"
FRAMES = 20
FPS = 30.0


def render_frames(build_dir, source_dir, out_dir):
    """FRAMES tip-camera frames at the frame rate, renamed to f_000.png ... (a printf pattern)."""
    times = ",".join(f"{k / FPS:.4f}" for k in range(FRAMES))
    subprocess.run([os.path.join(build_dir, "bin", "vine_sim_frames"),
                    os.path.join(source_dir, "config/scenarios/fig19_grow_to_light.yaml"),
                    os.path.join(out_dir, "sim"), "--at", times], check=True, capture_output=True, timeout=120)
    names = sorted(n for n in os.listdir(out_dir) if n.startswith("sim_"))
    assert len(names) == FRAMES, names
    for k, name in enumerate(names):
        os.rename(os.path.join(out_dir, name), os.path.join(out_dir, f"f_{k:03d}.png"))


def model_servo_yaml(source_dir, out_dir):
    with open(os.path.join(source_dir, "config/servo.yaml")) as f:
        text = f.read()
    assert "jacobian: calibrated" in text
    path = os.path.join(out_dir, "servo_model.yaml")
    with open(path, "w") as f:
        f.write(text.replace("jacobian: calibrated", "jacobian: model", 1))
    return path


def inner(build_dir, source_dir):
    import lcm
    import_lcm_types(source_dir)
    from vine_lcm import designation_t, image_feature_t
    with tempfile.TemporaryDirectory() as tmp:
        render_frames(build_dir, source_dir, tmp)
        commands_csv = os.path.join(tmp, "commands.csv")
        servo = subprocess.Popen([os.path.join(build_dir, "bin", "vine-servo"), "--config", model_servo_yaml(source_dir, tmp),
                                  "--lcm-url", URL, "--record-commands", commands_csv],
                                 cwd=source_dir, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        lc = lcm.LCM(URL)
        features = []
        lc.subscribe("VINE_FEATURE", lambda _, data: features.append(image_feature_t.decode(data)))
        done = threading.Event()

        def designate():  # the operator: target 0, repeated (latched) until the end
            d = designation_t()
            d.sequence, d.target_id, d.kind = 1, 0, designation_t.KIND_OBJECT
            while not done.is_set():
                d.utime = int(time.time() * 1e6)
                lc.publish("VINE_DESIGNATION", d.encode())
                time.sleep(0.1)

        operator = threading.Thread(target=designate)
        operator.start()
        try:
            time.sleep(1.5)  # the servo is up and has its waypoint
            tracker = subprocess.Popen([os.path.join(build_dir, "bin", "vine-tracker"), "--source",
                                        "images:" + os.path.join(tmp, "f_%03d.png"), "--fps", str(FPS), "--lcm-url", URL],
                                       cwd=source_dir, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            while tracker.poll() is None:
                lc.handle_timeout(50)
            end = time.time() + 0.5
            while time.time() < end:
                lc.handle_timeout(50)
        finally:
            done.set()
            operator.join()
            servo.send_signal(signal.SIGINT)
            servo_out, servo_err = servo.communicate(timeout=20)
        tracker_out, tracker_err = tracker.communicate(timeout=20)
        assert tracker.returncode == 0, tracker_err
        assert f"{FRAMES} features, 1 acquisitions" in tracker_out, tracker_out
        assert servo.returncode == 0, servo_err
        assert len(features) == FRAMES, len(features)
        assert all(f.valid for f in features), [f.valid for f in features]
        period_us = 1e6 / FPS
        first = features[0].frame_utime
        for k, f in enumerate(features):
            assert abs(f.frame_utime - first - round(k * period_us)) <= 1, (k, f.frame_utime - first)
            assert f.utime >= f.frame_utime
        with open(commands_csv) as f:
            rows = list(csv.DictReader(f))
        max_kpa = 13.8  # config/robot.yaml limits.max_pressure_kpa
        answered = {int(r["answered_frame_utime_us"]) for r in rows} - {0}
        frames = {f.frame_utime for f in features}
        assert answered and answered <= frames, (sorted(answered)[:5], sorted(frames)[:5])
        assert len(answered) >= FRAMES - 2, len(answered)
        for r in rows:
            for key in ("p1_kpa", "p2_kpa", "p3_kpa"):
                assert 0.0 <= float(r[key]) <= max_kpa, r
        assert any(int(r["state"]) == 2 for r in rows), {r["state"] for r in rows}  # servoing
        assert max(float(r[k]) for r in rows for k in ("p1_kpa", "p2_kpa", "p3_kpa")) > 0.05
        print(f"ok: {len(features)} features, {len(rows)} commands answering {len(answered)} frames")


if __name__ == "__main__":
    run_test_in_netns("trksrv", __file__, inner)
