#!/usr/bin/env python3
"""vine-launch inside a private network namespace: starts vine-valves and a process that
crashes, restarts the crashed one by policy while the run continues, records every channel
with lcm-logger, and on SIGTERM stops everything with the log closed and readable by LCM's
own tools (lcm.EventLog). Usage: launcher_test.py BUILD_DIR SOURCE_DIR"""
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from netns import children_named, run_test_in_netns  # noqa: E402


def ends_on_whole_event(log_path):
    """Walks the LCM log format (sync word, event number, timestamp, channel and data
    lengths, big-endian): True if the last event ends exactly at the end of the file."""
    import struct
    with open(log_path, "rb") as f:
        data = f.read()
    offset = 0
    while offset + 28 <= len(data):
        sync, _, _, channel_length, data_length = struct.unpack(">IqqII", data[offset:offset + 28])
        assert sync == 0xEDA1DA01, offset
        offset += 28 + channel_length + data_length
    return offset == len(data)


def inner(build_dir, source_dir):
    import lcm
    with tempfile.TemporaryDirectory() as tmp:
        launch = os.path.join(tmp, "launch.yaml")
        crash_marker = os.path.join(tmp, "crashes")
        with open(launch, "w") as f:
            f.write(f"""lcm_url: udpm://239.255.76.67:7667?ttl=0
log: {{enabled: true, directory: {tmp}/runs}}
stop_timeout_s: 2
processes:
  - name: valves
    command: [vine-valves, --config, {source_dir}/config/valves.yaml]
    restart: on-failure
  - name: crasher
    command: [sh, -c, "echo x >> {crash_marker}; sleep 0.3; exit 3"]
    restart: on-failure
    max_restarts: 2
    restart_delay_s: 0.2
""")
        launcher = subprocess.Popen([os.path.join(build_dir, "bin", "vine-launch"), launch, "--run-name", "t"],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(3.0)
        # Kill the valve controller outright: the launcher must restart it (exit 128 + 9).
        valves_pids = children_named(launcher.pid, "vine-valves")
        assert len(valves_pids) == 1, valves_pids
        os.kill(valves_pids[0], signal.SIGKILL)
        time.sleep(2.0)
        running = children_named(launcher.pid, "vine-valves")
        assert len(running) == 1 and running != valves_pids, (running, valves_pids)
        launcher.send_signal(signal.SIGTERM)
        out, err = launcher.communicate(timeout=20)
        assert launcher.returncode == 0, (launcher.returncode, out, err)
        assert "restarted valves" in out, out
        assert open(crash_marker).read().count("x") == 3, "crasher: 1 start + 2 restarts"
        assert "crasher: restarts 2, last exit 3" in out, out
        assert not os.path.exists(f"/proc/{running[0]}"), "the restarted vine-valves was left running"
        log_path = os.path.join(tmp, "runs", "t", "vine.lcmlog")
        channels = {}
        for event in lcm.EventLog(log_path, "r"):
            channels[event.channel] = channels.get(event.channel, 0) + 1
        assert channels.get("VINE_PRESSURE_STATE", 0) > 300, channels
        assert ends_on_whole_event(log_path), "the log ends inside an event"
        # The run's summary beside the log: restarts by process and real time from VINE_HEALTH.
        import json
        summary = json.load(open(os.path.join(tmp, "runs", "t", "summary.json")))
        assert summary["processes"]["crasher"] == {"restarts": 2, "last_exit_status": 3}, summary
        assert summary["processes"]["valves"]["restarts"] == 1, summary
        valves_health = summary["real_time"]["processes"].get("vine-valves", {})
        assert valves_health.get("health_windows", 0) >= 2, summary
        print("ok:", out.strip().splitlines()[-3:], channels)


if __name__ == "__main__":
    run_test_in_netns("launch", __file__, inner)
