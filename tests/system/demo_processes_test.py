#!/usr/bin/env python3
"""The multi-process demo over udpm inside a private network namespace: vine-launch starts
simulator, valves, IMU, tracker and servo from config/launch/demo.yaml; the servo
calibrates and servos (the light is reached in the lockstep test: real time on a loaded
2-core machine is not repeatable enough to require it here). From the LCM log: end-to-end
latency from a frame's utime to the command that answers it (median, 99th percentile); and
`vine replay --compare` on that log reproduces the servo's commands.
Usage: demo_processes_test.py BUILD_DIR SOURCE_DIR"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from netns import import_lcm_types, run_test_in_netns  # noqa: E402


def inner(build_dir, source_dir):
    import lcm
    import_lcm_types(source_dir)
    from vine_lcm import jacobian_calibration_t, pressure_command_t, servo_status_t, sim_truth_t
    with tempfile.TemporaryDirectory() as tmp:
        r = subprocess.run([os.path.join(build_dir, "bin", "vine-launch"), os.path.join(source_dir, "config/launch/demo.yaml"),
                            "--run-name", "demo", "--log-dir", tmp, "--duration", "38"],
                           cwd=source_dir, capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, (r.stdout[-3000:], r.stderr[-3000:])
        calibrated, closest, latencies_ms, states, last_frame = False, 1e9, [], set(), 0
        for e in lcm.EventLog(os.path.join(tmp, "demo", "vine.lcmlog"), "r"):
            if e.channel == "VINE_JACOBIAN_CALIBRATION":
                calibrated = jacobian_calibration_t.decode(e.data).ok
            elif e.channel == "VINE_SIM_TRUTH":
                closest = min(closest, sim_truth_t.decode(e.data).target_distance_m)
            elif e.channel == "VINE_SERVO_STATUS":
                states.add(servo_status_t.decode(e.data).state)
            elif e.channel == "VINE_PRESSURE_CMD":
                c = pressure_command_t.decode(e.data)
                if c.answered_frame_utime > last_frame:  # the first command answering a frame
                    last_frame = c.answered_frame_utime
                    latencies_ms.append((c.utime - c.answered_frame_utime) / 1000.0)
        assert calibrated, r.stdout[-2000:]
        assert closest < 1.0, closest
        latencies_ms.sort()
        median = latencies_ms[len(latencies_ms) // 2]
        p99 = latencies_ms[int(0.99 * (len(latencies_ms) - 1))]
        print(f"ok: closest approach {closest:.3f} m, frame-to-command latency median {median:.1f} ms, "
              f"p99 {p99:.1f} ms over {len(latencies_ms)} commands")
        assert servo_status_t.STATE_ALIGNED in states or servo_status_t.STATE_SERVOING in states, states
        assert len(latencies_ms) > 100, len(latencies_ms)
        # The multi-process log through `vine replay`: the logger's order is not the servo's, the
        # logger starts after the servo and is stopped mid-event (--accept-truncated). Exact unless
        # the logger dropped an input the servo used (UDP under load): then only reported.
        replay = subprocess.run([os.path.join(build_dir, "bin", "vine"), "replay", os.path.join(tmp, "demo", "vine.lcmlog"),
                                 "--compare", "--accept-truncated"], cwd=source_dir, capture_output=True, text=True,
                                timeout=120)
        assert replay.returncode in (0, 1), (replay.returncode, replay.stderr)
        result = json.loads(replay.stdout)
        print("replay:", {k: result[k] for k in ("steps", "missing_inputs", "missing_steps", "starts_mid_run", "divergence")})
        assert result["steps"] > 1000, result
        if result["missing_inputs"] <= 1 and result["missing_steps"] == 0:  # the first input can predate the logger
            assert replay.returncode == 0 and result["divergence"] is None, result


if __name__ == "__main__":
    run_test_in_netns("demo", __file__, inner)
