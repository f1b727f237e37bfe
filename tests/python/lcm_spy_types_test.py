#!/usr/bin/env python3
"""lcm-spy finds every Vine type with the build's jar on its CLASSPATH (as the README starts
it), under Xvfb, reading a log through LCM's file provider (no multicast).
Usage: lcm_spy_types_test.py BUILD SOURCE JAR"""
import os
import re
import signal
import subprocess
import sys
import time

build, source, jar = sys.argv[1:4]
expected = len([f for f in os.listdir(os.path.join(source, "lcmtypes")) if f.endswith(".lcm")])
log = os.path.join(source, "data", "logs", "fig19_grow_to_light.lcmlog")
env = dict(os.environ, CLASSPATH=jar)
spy = subprocess.Popen(["xvfb-run", "-a", os.path.join(source, ".venv", "bin", "lcm-spy"),
                        "--lcm-url", f"file://{log}?speed=0"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                       start_new_session=True)
found = None
deadline = time.monotonic() + 60
try:
    for line in spy.stdout:
        m = re.match(r"Found (\d+) LCM types", line)
        if m:
            found = int(m.group(1))
            break
        if time.monotonic() > deadline:
            break
finally:
    os.killpg(spy.pid, signal.SIGTERM)   # the session this test started: xvfb-run, Xvfb, java
    spy.wait(timeout=30)
assert found == expected, f"lcm-spy found {found} LCM types, expected {expected}"
print(f"ok: lcm-spy found {found} LCM types")
