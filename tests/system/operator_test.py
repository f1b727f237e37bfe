#!/usr/bin/env python3
"""`vine op` as an operator runs it, over udpm inside a private network namespace, against a
running vine-valves: `vent` vents at once (the next valve outputs open every sPAM vent valve,
the state says EMERGENCY) and `vent --reset` leaves it; `grow --rate R --duration S` sends R
then a stop S later, `stop` a zero rate; `designate` a target id or a pixel; `pause` and
`resume` reach VINE_OPERATOR; `grow --when-aligned S` resumes growth only once the servo says
it is aligned (exit 1, nothing sent, when it does not within S). Bad input exits 2 and sends
nothing.
Usage: operator_test.py BUILD_DIR SOURCE_DIR"""
import json
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from netns import import_lcm_types, run_test_in_netns  # noqa: E402

URL = "udpm://239.255.76.67:7667?ttl=0"


def inner(build_dir, source_dir):
    import lcm
    import_lcm_types(source_dir)
    from vine_lcm import designation_t, growth_command_t, operator_command_t, pressure_state_t, valve_output_t
    vine = os.path.join(build_dir, "bin", "vine")
    valves = subprocess.Popen([os.path.join(build_dir, "bin", "vine-valves"), "--config",
                               os.path.join(source_dir, "config", "valves.yaml"), "--lcm-url", URL],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lc = lcm.LCM(URL)
    got = {"state": [], "output": [], "growth": [], "designation": [], "operator": []}
    lc.subscribe("VINE_PRESSURE_STATE", lambda c, d: got["state"].append((time.time(), pressure_state_t.decode(d))))
    lc.subscribe("VINE_VALVE_OUTPUT", lambda c, d: got["output"].append((time.time(), valve_output_t.decode(d))))
    lc.subscribe("VINE_GROWTH_CMD", lambda c, d: got["growth"].append((time.time(), growth_command_t.decode(d))))
    lc.subscribe("VINE_DESIGNATION", lambda c, d: got["designation"].append(designation_t.decode(d)))
    lc.subscribe("VINE_OPERATOR", lambda c, d: got["operator"].append(operator_command_t.decode(d)))

    def pump(seconds):
        end = time.time() + seconds
        while time.time() < end:
            lc.handle_timeout(5)

    def op(*args, expect=0):
        r = subprocess.run([vine, "op"] + list(args) + ["--lcm-url", URL], capture_output=True, text=True, timeout=30)
        assert r.returncode == expect, (args, r.returncode, r.stderr)
        return json.loads(r.stdout.splitlines()[0]) if expect == 0 else r.stderr

    try:
        pump(1.0)
        assert got["state"], "vine-valves publishes no state"
        sent = op("vent")
        assert sent["channel"] == "VINE_EMERGENCY_VENT" and sent["vent"]["reset"] is False, sent
        pump(0.2)
        vented_at = sent["utime"] * 1e-6
        after = [m for t, m in got["state"] if m.utime * 1e-6 > vented_at]
        first = next(m for m in after if m.watchdog == pressure_state_t.WATCHDOG_EMERGENCY)
        assert (first.utime * 1e-6 - vented_at) < 0.05, ("vented within a state period or so", first.utime * 1e-6 - vented_at, sent)
        assert all(m.watchdog == pressure_state_t.WATCHDOG_EMERGENCY for m in after if m.utime >= first.utime)
        outputs = [m for t, m in got["output"] if m.utime * 1e-6 > vented_at + 0.01]
        assert outputs and all(v == -1.0 for m in outputs for v in m.spam_valve), "sPAM vent valves open"
        stops = [m for t, m in got["growth"] if m.rate_per_s == 0.0]
        assert stops, "the vent stops growth"
        op("vent", "--reset")
        pump(0.2)
        assert got["state"][-1][1].watchdog != pressure_state_t.WATCHDOG_EMERGENCY, "reset leaves the emergency"

        got["growth"].clear()
        op("grow", "--rate", "0.02", "--duration", "0.3")
        pump(0.2)
        rates = [(t, m.rate_per_s) for t, m in got["growth"]]
        assert [r for _, r in rates] == [0.02, 0.0], rates
        op("stop")
        pump(0.2)
        assert got["growth"][-1][1].rate_per_s == 0.0

        # Resuming after a stop: not before the servo is aligned again.
        got["growth"].clear()
        err = op("grow", "--rate", "0.02", "--when-aligned", "0.5", expect=1)
        assert "not aligned within 0.5 s" in err, err
        pump(0.2)
        assert not got["growth"], "sent without an aligned servo"
        servo_status_t = __import__("vine_lcm", fromlist=["servo_status_t"]).servo_status_t

        def fake_servo(state, seconds):
            end = time.time() + seconds
            while time.time() < end:
                s = servo_status_t()
                s.utime, s.state = int(time.time() * 1e6), state
                lc.publish("VINE_SERVO_STATUS", s.encode())
                time.sleep(0.02)
        import threading
        servo = threading.Thread(target=lambda: (fake_servo(servo_status_t.STATE_SERVOING, 0.5),
                                                 fake_servo(servo_status_t.STATE_ALIGNED, 1.5)))
        servo.start()
        started = time.time()
        sent = op("grow", "--rate", "0.03", "--when-aligned", "5")
        servo.join()
        assert sent["grow"]["rate_per_s"] == 0.03 and sent["utime"] * 1e-6 > started + 0.45, (sent, started)
        pump(0.2)
        assert [m.rate_per_s for _, m in got["growth"]] == [0.03], got["growth"]

        op("designate", "--target-id", "1")
        op("designate", "--pixel", "320.5,240")
        op("pause")
        op("resume")
        pump(0.3)
        d = got["designation"]
        assert [(x.kind, x.target_id) for x in d] == [(designation_t.KIND_OBJECT, 1), (designation_t.KIND_PIXEL, 0)], d
        assert list(d[1].pixel_uv) == [320.5, 240.0], d[1].pixel_uv
        assert [c.command for c in got["operator"]] == [operator_command_t.COMMAND_HOLD, operator_command_t.COMMAND_RESUME]

        n = sum(len(v) for k, v in got.items() if k in ("growth", "designation", "operator"))
        assert "--rate must be >= 0" in op("grow", "--rate", "-1", expect=2)
        assert "exactly one of --pixel" in op("designate", expect=2)
        assert "--pixel: v 'x' is not a number" in op("designate", "--pixel", "3,x", expect=2)
        assert "--pixel: u 'nan' is not a finite number" in op("designate", "--pixel", "nan,1", expect=2)
        pump(0.3)
        assert n == sum(len(v) for k, v in got.items() if k in ("growth", "designation", "operator")), "bad input sent"
        print(f"ok: vent acted {1000 * (first.utime * 1e-6 - vented_at):.1f} ms after the command; grow, stop, "
              f"designate, pause, resume received")
    finally:
        valves.send_signal(signal.SIGTERM)
        valves.communicate(timeout=10)


if __name__ == "__main__":
    run_test_in_netns("op", __file__, inner)
