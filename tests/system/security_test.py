#!/usr/bin/env python3
"""Trust on the bus (docs/security.md), over udpm inside a private network namespace, against a
vine-valves started with a bus key as a user would (`vine key new`, --key-file):
- signed commands and sensor readings (tests/system/bus_auth.py, written apart from the C++)
  are obeyed, and the valves' own state messages verify with the key;
- foreign (unsigned), wrongly keyed, stale (10 s old) and replayed commands are refused,
  counted in VINE_PRESSURE_STATE's commands_dropped, and never feed the watchdog: with only
  those (or two captured commands alternated at 30 Hz) on the bus, the valves vent;
- malformed VINE_EMERGENCY_VENT messages count in vine-valves' VINE_HEALTH, malformed
  VINE_JACOBIAN_CALIBRATION messages in vine-sim's;
- `vine op vent` is confirmed by the state and says how long it took; `--reset` likewise;
  with another key, or with no valve controller, it is not confirmed within 500 ms: exit 1;
- a key file others can read is refused with exit 2.
Usage: security_test.py BUILD_DIR SOURCE_DIR"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bus_auth import Signer, load_key, verify  # noqa: E402
from netns import import_lcm_types, run_test_in_netns  # noqa: E402

URL = "udpm://239.255.76.67:7667?ttl=0"


def inner(build_dir, source_dir):
    import lcm
    import_lcm_types(source_dir)
    from vine_lcm import emergency_vent_t, pressure_command_t, pressure_state_t, process_health_t, sensor_pressures_t
    bin_dir = os.path.join(build_dir, "bin")
    vine = os.path.join(bin_dir, "vine")
    work = tempfile.mkdtemp(prefix="vine_security_")
    key_path, other_key_path = os.path.join(work, "bus.key"), os.path.join(work, "other.key")
    for path in (key_path, other_key_path):
        r = subprocess.run([vine, "key", "new", path], capture_output=True, text=True, timeout=30)
        assert r.returncode == 0, r.stderr
        assert os.stat(path).st_mode & 0o777 == 0o600, oct(os.stat(path).st_mode)
    key, other_key = load_key(key_path), load_key(other_key_path)

    # A key file others can read: refused before anything runs.
    loose = os.path.join(work, "loose.key")
    with open(loose, "w") as f:
        f.write(open(key_path).read())
    os.chmod(loose, 0o644)
    r = subprocess.run([os.path.join(bin_dir, "vine-valves"), "--config", os.path.join(source_dir, "config", "valves.yaml"),
                        "--lcm-url", URL, "--key-file", loose], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "chmod 600" in r.stderr and loose in r.stderr, (r.returncode, r.stderr)

    valves = subprocess.Popen([os.path.join(bin_dir, "vine-valves"), "--config", os.path.join(source_dir, "config", "valves.yaml"),
                               "--lcm-url", URL, "--key-file", key_path],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lc = lcm.LCM(URL)
    plant, servo, attacker = Signer(key), Signer(key), Signer(other_key)
    states, health, unverified = [], {}, []
    captured = []  # the servo's signed commands as they went over the wire

    def on_state(channel, data):
        lcm_bytes = verify(key, channel, data)
        if lcm_bytes is None:
            unverified.append(channel)
            return
        states.append(pressure_state_t.decode(data))  # LCM's decoder reads its own bytes only

    def on_health(channel, data):
        m = process_health_t.decode(data)
        health[m.process] = m

    lc.subscribe("VINE_PRESSURE_STATE", on_state)
    lc.subscribe("VINE_HEALTH", on_health)

    def command_bytes(p1, seq, utime=None):
        c = pressure_command_t()
        c.utime = int(time.time() * 1e6) if utime is None else utime
        c.sequence = seq
        c.spam_pressure_kpa = [p1, 0.0, 0.0]
        c.main_tube_pressure_kpa = 10.0
        return c.encode()

    def pump(seconds, every_33ms=None):
        """Signed sensor readings (the plant holds the set-point) at 500 Hz; every_33ms(k)."""
        end, next_cmd, k = time.time() + seconds, time.time(), 0
        while time.time() < end:
            s = sensor_pressures_t()
            s.utime = int(time.time() * 1e6)
            last = states[-1] if states else None
            s.spam_pressure_kpa = list(last.setpoint_spam_pressure_kpa) if last else [0.0, 0.0, 0.0]
            s.main_tube_pressure_kpa = last.setpoint_main_tube_pressure_kpa if last else 0.0
            lc.publish("VINE_SENSOR_PRESSURES", plant.sign("VINE_SENSOR_PRESSURES", s.encode()))
            if every_33ms and time.time() >= next_cmd:
                next_cmd += 1.0 / 30
                every_33ms(k)
                k += 1
            lc.handle_timeout(2)
            while lc.handle_timeout(0) > 0:
                pass

    def servo_command(k):
        data = servo.sign("VINE_PRESSURE_CMD", command_bytes(4.0, 1000 + k))
        captured.append(data)
        lc.publish("VINE_PRESSURE_CMD", data)

    def op(*args, expect=0):
        r = subprocess.run([vine, "op"] + list(args) + ["--lcm-url", URL], capture_output=True, text=True, timeout=30)
        assert r.returncode == expect, (args, r.returncode, r.stdout, r.stderr)
        return json.loads(r.stdout.splitlines()[-1]), r.stderr

    try:
        pump(1.5, servo_command)
        assert states, f"no verified VINE_PRESSURE_STATE ({len(unverified)} unverified)"
        assert not unverified, f"{len(unverified)} state messages did not verify with the key"
        assert states[-1].watchdog == pressure_state_t.WATCHDOG_OK, states[-1].watchdog
        assert states[-1].setpoint_spam_pressure_kpa[0] == 4.0, "signed commands obeyed"
        accepted, dropped = states[-1].commands_accepted, states[-1].commands_dropped
        assert dropped == 0, dropped

        # Only refused commands for 1.3 s: foreign, wrongly keyed, stale, replayed.
        now_us = lambda: int(time.time() * 1e6)  # noqa: E731
        attacks = {
            "foreign": lambda k: command_bytes(9.0, 5000 + k),
            "wrong key": lambda k: attacker.sign("VINE_PRESSURE_CMD", command_bytes(9.0, 6000 + k)),
            "stale": lambda k: servo.sign("VINE_PRESSURE_CMD", command_bytes(9.0, 7000 + k), send_utime=now_us() - 10_000_000),
            "replayed": lambda k: captured[k % len(captured)],
        }
        refused = {}
        for name, make in attacks.items():
            sent = [0]

            def attack(k, make=make, sent=sent):
                lc.publish("VINE_PRESSURE_CMD", make(k))
                sent[0] += 1

            if name != "foreign":
                pump(0.3, servo_command)  # the servo is back: commanded, OK
                assert states[-1].watchdog == pressure_state_t.WATCHDOG_OK, (name, states[-1].watchdog)
            before = states[-1].commands_dropped
            pump(1.3, attack)
            assert states[-1].watchdog == pressure_state_t.WATCHDOG_VENTED, (name, states[-1].watchdog)
            assert max(max(s.setpoint_spam_pressure_kpa) for s in states[-200:]) < 9.0, name
            refused[name] = states[-1].commands_dropped - before
            assert refused[name] >= sent[0] - 2, (name, refused[name], sent[0])

        # Two captured commands alternated at 30 Hz: the watchdog still vents.
        pump(0.3, servo_command)
        pair = captured[-2:]
        pump(1.3, lambda k: lc.publish("VINE_PRESSURE_CMD", pair[k % 2]))
        assert states[-1].watchdog == pressure_state_t.WATCHDOG_VENTED, states[-1].watchdog

        # Malformed (but signed) emergency vents: counted in vine-valves' health.
        pump(1.2)
        dropped_before = health["vine-valves"].messages_dropped
        for k in range(20):
            lc.publish("VINE_EMERGENCY_VENT", plant.sign("VINE_EMERGENCY_VENT", emergency_vent_t().encode()[:-3]))
        pump(1.3)
        assert health["vine-valves"].messages_dropped >= dropped_before + 20, (dropped_before, health["vine-valves"])
        assert states[-1].watchdog != pressure_state_t.WATCHDOG_EMERGENCY

        # vine op vent, confirmed; reset, confirmed.
        pump(0.3, servo_command)
        sent, _ = op("vent", "--key-file", key_path)
        assert sent["confirmed"] is True and sent["confirmed_after_ms"] < 500, sent
        pump(0.2)
        assert states[-1].watchdog == pressure_state_t.WATCHDOG_EMERGENCY
        reset, _ = op("vent", "--reset", "--key-file", key_path)
        assert reset["confirmed"] is True, reset
        pump(0.2)
        assert states[-1].watchdog != pressure_state_t.WATCHDOG_EMERGENCY

        # With another key: refused by the valves, so never confirmed.
        wrong, err = op("vent", "--key-file", other_key_path, expect=1)
        assert wrong["confirmed"] is False and wrong["sent"] >= 5 and "NOT confirmed" in err, (wrong, err)
        pump(0.2)
        assert states[-1].watchdog != pressure_state_t.WATCHDOG_EMERGENCY, "a wrongly keyed vent is not obeyed"
        print(f"ok: refused {refused}; vent confirmed after {sent['confirmed_after_ms']:.1f} ms "
              f"({sent['sent']} sent), reset after {reset['confirmed_after_ms']:.1f} ms")
    finally:
        valves.send_signal(signal.SIGTERM)
        out, err = valves.communicate(timeout=10)
    assert valves.returncode == 0, (valves.returncode, err)

    # No valve controller at all: not confirmed, exit 1, within about the timeout.
    t0 = time.time()
    nobody, err = op("vent", "--key-file", key_path, expect=1)
    assert nobody["confirmed"] is False and time.time() - t0 < 5.0, nobody

    # Malformed calibration results to the simulator: counted in vine-sim's health.
    sim = subprocess.Popen([os.path.join(bin_dir, "vine-sim"), "--scenario",
                            os.path.join(source_dir, "config", "scenarios", "fig19_grow_to_light.yaml"),
                            "--grey", "--hold-growth-until-calibrated", "--lcm-url", URL, "--key-file", key_path],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        end = time.time() + 20
        while "vine-sim" not in health and time.time() < end:
            lc.handle_timeout(50)
        assert "vine-sim" in health, "no VINE_HEALTH from vine-sim"
        before = health["vine-sim"].messages_dropped
        # Batches of 10 until 10 are counted, for up to 15 s: with two sweeps beside the suite,
        # none of a single batch had been counted within 5 s (UDP may drop datagrams before a
        # starved simulator reads its socket, which also carries its own camera frames). What
        # is tested is that malformed messages read are counted, not acted on.
        sent_malformed = 0
        end = time.time() + 15
        while time.time() < end and health["vine-sim"].messages_dropped < before + 10:
            for k in range(10):
                lc.publish("VINE_JACOBIAN_CALIBRATION", plant.sign("VINE_JACOBIAN_CALIBRATION", os.urandom(60)))
            sent_malformed += 10
            batch_end = time.time() + 1.5
            while time.time() < batch_end and health["vine-sim"].messages_dropped < before + 10:
                lc.handle_timeout(50)
        dropped = health["vine-sim"].messages_dropped - before
        assert dropped >= 10, (before, sent_malformed, health["vine-sim"])
        assert health["vine-sim"].status == "scenario held", "a malformed calibration releases nothing"
    finally:
        sim.send_signal(signal.SIGTERM)
        sim.communicate(timeout=10)
    print(f"ok: malformed calibrations counted by vine-sim ({health['vine-sim'].messages_dropped} dropped)")


if __name__ == "__main__":
    run_test_in_netns("security", __file__, inner)
