#!/usr/bin/env python3
"""vine-valves as a separate process over udpm, inside a private network namespace: it
regulates a plant that this test plays (sensor pressures from the valve outputs), holds and
then vents when the command stream goes silent, counts malformed commands, and exits 0 on
SIGTERM. Usage: valves_process_test.py BUILD_DIR SOURCE_DIR"""
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from netns import import_lcm_types, run_test_in_netns  # noqa: E402

URL = "udpm://239.255.76.67:7667?ttl=0"


def inner(build_dir, source_dir):
    import lcm
    import_lcm_types(source_dir)
    if True:
        from vine_lcm import growth_command_t, pressure_command_t, pressure_state_t, sensor_pressures_t, valve_output_t
        valves = subprocess.Popen([os.path.join(build_dir, "bin", "vine-valves"), "--config",
                                   os.path.join(source_dir, "config", "valves.yaml"), "--lcm-url", URL],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        lc = lcm.LCM(URL)
        plant = [0.0, 0.0, 0.0, 0.0]
        drive = [0.0, 0.0, 0.0, 0.0]
        states = []
        growth_stops = []

        def on_valves(_, data):
            m = valve_output_t.decode(data)
            drive[:] = list(m.spam_valve) + [m.main_tube_valve]

        def on_state(_, data):
            states.append(pressure_state_t.decode(data))

        def on_growth(_, data):
            if growth_command_t.decode(data).rate_per_s == 0.0:
                growth_stops.append(time.time())

        lc.subscribe("VINE_VALVE_OUTPUT", on_valves)
        lc.subscribe("VINE_PRESSURE_STATE", on_state)
        lc.subscribe("VINE_GROWTH_CMD", on_growth)
        seq = [0]

        def run(seconds, command=None, junk=False):
            end = time.time() + seconds
            next_cmd = time.time()
            last = time.time()
            while time.time() < end:
                now = time.time()
                dt = now - last
                last = now
                for k in range(4):  # the plant: fill toward 30 kPa, vent toward 0
                    u = max(-1.0, min(1.0, drive[k]))
                    plant[k] += dt * (u * 3.0 * (30.0 - plant[k]) if u > 0 else u * 3.0 * plant[k])
                s = sensor_pressures_t()
                s.utime = int(now * 1e6)
                s.spam_pressure_kpa = plant[:3]
                s.main_tube_pressure_kpa = plant[3]
                lc.publish("VINE_SENSOR_PRESSURES", s.encode())
                if command and now >= next_cmd:
                    next_cmd = now + 1.0 / 30
                    seq[0] += 1
                    c = pressure_command_t()
                    c.utime = int(now * 1e6)
                    c.sequence = seq[0]
                    c.spam_pressure_kpa = command[:3]
                    c.main_tube_pressure_kpa = command[3]
                    lc.publish("VINE_PRESSURE_CMD", c.encode())
                    if junk:
                        lc.publish("VINE_PRESSURE_CMD", os.urandom(40))
                        lc.publish("VINE_PRESSURE_CMD", c.encode()[:-5])
                lc.handle_timeout(1)
                while lc.handle_timeout(0) > 0:  # drain: the receive buffer must not overflow
                    pass

        try:
            time.sleep(0.5)
            run(3.0, command=[5.0, 0.0, 2.0, 10.0], junk=True)
            assert states, "no VINE_PRESSURE_STATE received"
            last = states[-1]
            assert abs(plant[0] - 5.0) < 0.3, plant
            assert abs(plant[2] - 2.0) < 0.3, plant
            assert last.watchdog == 0, last.watchdog
            assert last.commands_dropped >= 100, last.commands_dropped
            rate = (len(states) - 1) / ((states[-1].utime - states[0].utime) * 1e-6)
            gaps = sorted(b.utime - a.utime for a, b in zip(states, states[1:]))
            # 100 Hz nominal; the median period is the robust measure on a loaded 2-core machine.
            assert gaps[len(gaps) // 2] <= 10100 and rate >= 80, f"state rate {rate:.0f} Hz, gaps median {gaps[len(gaps)//2]} max {gaps[-1]} us"
            run(0.5)  # silent: hold
            assert states[-1].watchdog == 1, states[-1].watchdog
            assert abs(plant[0] - 5.0) < 0.5, plant
            run(1.5)  # still silent: vent and stop growth
            assert states[-1].watchdog == 2, states[-1].watchdog
            assert plant[0] < 1.0, plant
            assert growth_stops, "no growth stop"
            print(f"ok: {len(states)} states, {last.commands_dropped} dropped, plant {plant}")
        finally:
            valves.send_signal(signal.SIGTERM)
            out, err = valves.communicate(timeout=10)
        assert valves.returncode == 0, (valves.returncode, err)
        assert "vine-valves: stopped" in out, out


if __name__ == "__main__":
    run_test_in_netns("valves", __file__, inner)
