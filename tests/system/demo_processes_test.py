#!/usr/bin/env python3
"""`vine demo` as a user runs it (no --lockstep): simulator, valves, IMU, tracker and servo as
separate processes over udpm in the private network namespace that vine demo makes itself.
Mid-run (after the start-up calibration) one process is killed (SIGKILL; default the tracker,
--kill vine-servo the servo, --kill vine-valves the valves): the launcher restarts it and the
run still reaches the light. A killed servo comes back with the calibration it persisted (no
strokes) and the scenario's operator resumes growth once it is aligned again; a killed
valve controller is measured: the largest sPAM pressure excursion during its restart. Checks summary.json (targets, calibration, pressures,
messages, drops, restarts), the LCM log (readable by LCM's own reader; VINE_HEALTH from all
five processes at ~1 Hz, the restarted tracker under a new pid, the valve loop at 500 Hz),
and prints the frame-to-command latency (median, p99) and the valve loop's lateness. Without
root, vine demo refuses (exit 1, suggesting --lockstep) and writes nothing. Finally
`vine replay --compare` on the run's log reproduces the servo's commands (docs/replay.md).
Usage: demo_processes_test.py BUILD_DIR SOURCE_DIR [--kill vine-tracker|vine-servo|vine-valves]"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from log_stats import lateness, run_statistics  # noqa: E402
from netns import children_named, import_lcm_types  # noqa: E402

PROCESSES = ("vine-valves", "vine-imu", "vine-sim", "vine-tracker", "vine-servo")


LAUNCH_NAMES = {"vine-tracker": "tracker", "vine-servo": "servo", "vine-valves": "valves"}


def run_demo_killing(vine, source, out, process, after_s):
    demo = subprocess.Popen([vine, "demo", "--out", out], cwd=source, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    killed, err_lines = [], []

    def watch_stderr():
        for line in demo.stderr:
            err_lines.append(line)
            if line.startswith("vine demo: calibration ok") and not killed:
                time.sleep(after_s)
                pids = children_named(demo.pid, process)
                assert len(pids) == 1, pids
                killed.append((pids[0], time.time()))
                os.kill(pids[0], signal.SIGKILL)

    watcher = threading.Thread(target=watch_stderr)
    watcher.start()
    out_text = demo.stdout.read()
    demo.wait(timeout=150)
    watcher.join()
    err = "".join(err_lines)
    assert demo.returncode == 0, (demo.returncode, err[-3000:])
    assert killed, err[-3000:]
    assert f"vine-launch: restarted {LAUNCH_NAMES[process]}" in err, err[-3000:]
    return json.loads(out_text.strip().splitlines()[-1]), killed[0][1]


def check_summary(s, out, killed="tracker"):
    with open(os.path.join(out, "summary.json")) as f:
        assert json.load(f) == s
    assert s["mode"] == "processes", s["mode"]
    assert all(t["reached"] for t in s["targets"]), s["targets"]
    assert s["targets"][0]["closest_approach_m"] < 0.05, s["targets"]
    assert s["calibration"]["ok"], s["calibration"]
    assert 0.0 < s["max_pressure_kpa"] <= 13.8, s["max_pressure_kpa"]
    assert s["processes"][killed]["restarts"] == 1, s["processes"]
    assert all(p["restarts"] == 0 for n, p in s["processes"].items() if n != killed), s["processes"]
    for channel in ("VINE_CAMERA", "VINE_FEATURE", "VINE_PRESSURE_CMD", "VINE_SIM_TRUTH", "VINE_HEALTH"):
        assert s["messages"].get(channel, 0) > 0, (channel, s["messages"])
    assert set(PROCESSES) <= set(s["drops"]), s["drops"]
    assert s["bus_key"] == os.path.join(out, "bus.key") and os.stat(s["bus_key"]).st_mode & 0o777 == 0o600, s["bus_key"]
    for plot in ("angular_error.png", "pressures.png", "tip_path.png"):
        assert os.path.getsize(os.path.join(out, plot)) > 1000, plot


def check_health(health, killed="vine-tracker", killed_pid_count_min=2):
    assert set(PROCESSES) <= set(health), sorted(health)
    for name in PROCESSES:
        h = health[name]
        span_s = (h[-1].utime - h[0].utime) * 1e-6
        assert len(h) >= 0.7 * span_s, (name, len(h), span_s)  # ~1 Hz (the tracker's gap: restart)
        assert all(m.status for m in h), name
    assert len({m.pid for m in health[killed]}) >= killed_pid_count_min, f"restarted {killed}: new pid"
    assert lateness(health["vine-valves"])["step_rate_hz"] > 450, lateness(health["vine-valves"])
    assert sum(m.input_steps for m in health["vine-tracker"]) > 100, "tracker steps on frames"
    assert sum(m.input_steps for m in health["vine-servo"]) > 100, "servo steps on features"
    assert {m.status for m in health["vine-valves"]} & {"ok"}, {m.status for m in health["vine-valves"]}


def pressure_excursion(log_path, killed_at_s, window_s=3.0):
    """The largest |true sPAM pressure - the servo's last set-point| [kPa] (VINE_SIM_TRUTH
    against VINE_PRESSURE_CMD, by the logger's clock) in the window_s after the kill, and in the
    window_s before it (the baseline)."""
    import lcm
    from vine_lcm import pressure_command_t, sim_truth_t
    kill_us = int(killed_at_s * 1e6)
    setpoint, before, after, peak = None, 0.0, 0.0, 0.0
    for e in lcm.EventLog(log_path, "r"):
        if e.channel == "VINE_PRESSURE_CMD":
            setpoint = pressure_command_t.decode(e.data).spam_pressure_kpa
        elif e.channel == "VINE_SIM_TRUTH" and setpoint is not None:
            truth = sim_truth_t.decode(e.data).spam_pressure_kpa
            gap = max(abs(p - q) for p, q in zip(truth, setpoint))
            if kill_us - window_s * 1e6 <= e.timestamp < kill_us:
                before = max(before, gap)
            elif kill_us <= e.timestamp < kill_us + window_s * 1e6:
                after, peak = max(after, gap), max(peak, max(truth))
    return {"before_kpa": before, "after_kpa": after, "peak_true_kpa": peak}


def check_servo_recovery(out):
    """The restarted servo resumed with the persisted calibration; the simulator's operator saw
    any growth stop lifted once the servo was aligned again."""
    with open(os.path.join(out, "processes", "servo.log")) as f:
        servo_log = f.read()
    assert servo_log.count("calibration: resumed from") == 1, servo_log[-2000:]
    with open(os.path.join(out, "processes", "sim.log")) as f:
        sim_log = f.read()
    stops, resumes = sim_log.count("vine-sim: growth stopped"), sim_log.count("vine-sim: growth resumed")
    assert resumes == stops, sim_log[-2000:]
    return stops


def check_refused_without_root(vine, source, out):
    r = subprocess.run(["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", vine, "demo", "--out", out],
                       cwd=source, capture_output=True, text=True, timeout=60)
    assert r.returncode == 1, (r.returncode, r.stderr)
    assert "private network namespace" in r.stderr and "--lockstep" in r.stderr, r.stderr
    assert not os.path.exists(os.path.join(out, "summary.json")), "wrote a summary"


def main():
    build, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    process = sys.argv[sys.argv.index("--kill") + 1] if "--kill" in sys.argv else "vine-tracker"
    vine = os.path.join(build, "bin", "vine")
    import_lcm_types(source)
    with tempfile.TemporaryDirectory() as tmp:
        os.chmod(tmp, 0o777)
        if process == "vine-tracker":
            check_refused_without_root(vine, source, os.path.join(tmp, "refused"))
        out = os.path.join(tmp, "demo")
        s, killed_at = run_demo_killing(vine, source, out, process, after_s=2.0 if process == "vine-tracker" else 3.0)
        check_summary(s, out, LAUNCH_NAMES[process])
        log = os.path.join(out, "vine.lcmlog")
        stats = run_statistics(log)
        check_health(stats["health"], process)
        made, valves = stats["latency_ms"]["made"], lateness(stats["health"]["vine-valves"])
        print(f"ok: {process} killed, reached {s['targets'][0]['time_s']:.1f} s, frame-to-command latency median {made['median']:.1f} ms, "
              f"p99 {made['p99']:.1f} ms over {made['count']} frames; valve loop lateness mean {valves['mean_us']:.0f} us, "
              f"p99 {valves['p99_us']:.0f} us, max {valves['max_us']:.0f} us; wall {s['wall_s']:.0f} s")
        assert made["count"] > 100, made
        if process == "vine-servo":
            print(f"servo: resumed with the persisted calibration; growth stops lifted on alignment: {check_servo_recovery(out)}")
        if process == "vine-valves":
            print("valves restart: sPAM pressure excursion", pressure_excursion(log, killed_at))
        if process != "vine-servo":  # a restarted servo's log cannot be replayed as one servo's
            check_replay(vine, source, log)


def check_replay(vine, source, log):
    """The multi-process log through `vine replay`: the logger's order is not the servo's and
    the logger starts after the servo; the log ends on a whole event (the launcher sees to
    it). Exact unless the logger dropped an input the servo used (UDP under load): then only
    reported (docs/replay.md)."""
    replay = subprocess.run([vine, "replay", log, "--compare"], cwd=source,
                            capture_output=True, text=True, timeout=120)
    assert replay.returncode in (0, 1), (replay.returncode, replay.stderr)
    assert "truncated" not in replay.stderr, replay.stderr  # the launcher leaves whole events
    result = json.loads(replay.stdout)
    print("replay:", {k: result[k] for k in ("steps", "missing_inputs", "missing_steps", "starts_mid_run", "divergence")})
    assert result["steps"] > 1000, result
    if result["missing_inputs"] <= 1 and result["missing_steps"] == 0:  # the first input can predate the logger
        assert replay.returncode == 0 and result["divergence"] is None, result


if __name__ == "__main__":
    main()
