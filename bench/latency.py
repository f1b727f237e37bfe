#!/usr/bin/env python3
"""Frame-to-command latency of the multi-process system and the valve loop's period jitter,
over udpm inside a private network namespace that this script makes and removes (needs
root; never multicasts in the host namespace). Runs config/launch/demo.yaml (simulator
with 640x480 frames, valves, IMU, tracker on vpDot2, servo; or --launch FILE) for
--duration seconds with vine-launch, recording every channel (frames included), then reads the run's LCM log: latency from each frame's utime to the first
command answering it (made: the command's utime; delivered: lcm-logger's receive time), the
tracker and servo stages, and every process's VINE_HEALTH (step rate, lateness of the
periodic steps: mean, p99, max; real-time factor and overruns). Prints one JSON object.
--hog N starts N busy-loop processes (one pinned to each CPU in turn) for the run: a loaded
machine, every core busy with another program; they are ended by pid afterwards.
Usage: bench/latency.py BUILD_DIR SOURCE_DIR [--duration S] [--launch FILE] [--hog N]   (docs/system.md)"""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "system"))
from log_stats import lateness, run_statistics  # noqa: E402
from netns import import_lcm_types, run_test_in_netns  # noqa: E402


def duration_arg(default=25.0):
    return float(sys.argv[sys.argv.index("--duration") + 1]) if "--duration" in sys.argv else default


def launch_arg():
    return os.path.abspath(sys.argv[sys.argv.index("--launch") + 1]) if "--launch" in sys.argv else None


def hog_arg():
    return int(sys.argv[sys.argv.index("--hog") + 1]) if "--hog" in sys.argv else 0


def start_hogs(count):
    """`count` busy loops, the k-th pinned to CPU k mod the CPUs this process may use."""
    cpus = sorted(os.sched_getaffinity(0))
    hogs = []
    for k in range(count):
        cpu = cpus[k % len(cpus)]
        hogs.append(subprocess.Popen([sys.executable, "-c", "while True: pass"],
                                     preexec_fn=lambda cpu=cpu: os.sched_setaffinity(0, {cpu})))
    return hogs


def stop_hogs(hogs):
    for h in hogs:
        h.kill()
        h.wait()


def inner(build_dir, source_dir):
    import_lcm_types(source_dir)
    launch = launch_arg() or os.path.join(source_dir, "config/launch/demo.yaml")
    hogs = start_hogs(hog_arg())
    try:
        stats = run_launch(build_dir, source_dir, launch)
    finally:
        stop_hogs(hogs)
    result = {"hogs": len(hogs), "latency_ms": stats["latency_ms"],
              "lateness_us": {p: lateness(h) for p, h in sorted(stats["health"].items())}}
    print(json.dumps(result, indent=1))


def run_launch(build_dir, source_dir, launch):
    with tempfile.TemporaryDirectory() as tmp:
        r = subprocess.run([os.path.join(build_dir, "bin", "vine-launch"), launch, "--log-channels", ".*",
                            "--run-name", "bench", "--log-dir", tmp, "--duration", str(duration_arg())],
                           cwd=source_dir, capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            sys.exit(f"vine-launch failed ({r.returncode}):\n{r.stderr[-3000:]}")
        return run_statistics(os.path.join(tmp, "bench", "vine.lcmlog"))


if __name__ == "__main__":
    run_test_in_netns("bench", __file__, inner, timeout_s=duration_arg() + 120)
