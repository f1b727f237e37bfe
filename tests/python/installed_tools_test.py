#!/usr/bin/env python3
"""`cmake --install` gives working tools away from the source tree: into a scratch prefix,
then from another folder, the installed `vine` finds its configs beside its install (an edited
installed copy of config/robot.yaml wins over the source tree's), `vine demo --lockstep` runs
the Fig. 19 scenario to the light, and `vine export` works with the installed Python package.
Usage: installed_tools_test.py BUILD SOURCE"""
import json
import os
import subprocess
import sys
import tempfile

build, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])


def run(argv, cwd, timeout=600):
    r = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, (argv, r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    return r.stdout


with tempfile.TemporaryDirectory() as tmp:
    prefix, elsewhere = os.path.join(tmp, "prefix"), os.path.join(tmp, "elsewhere")
    os.makedirs(elsewhere)
    run(["cmake", "--install", build, "--prefix", prefix], cwd=tmp)
    vine = os.path.join(prefix, "bin", "vine")
    for tool in ("vine", "vine-launch", "vine-sim", "vine-valves", "vine-imu", "vine-tracker", "vine-servo"):
        assert os.access(os.path.join(prefix, "bin", tool), os.X_OK), tool
    for f in ("share/vine/config/robot.yaml", "share/vine/config/scenarios/fig19_grow_to_light.yaml",
              "lib/vine/python/vine_tools/__init__.py", "lib/vine/python/vine_lcm/__init__.py",
              "share/java/vine_lcmtypes.jar"):
        assert os.path.isfile(os.path.join(prefix, f)), f

    # The installed config is the one found (not the source tree's): edit it and see the change.
    installed_robot = os.path.join(prefix, "share", "vine", "config", "robot.yaml")
    with open(installed_robot) as f:
        text = f.read()
    with open(installed_robot, "w") as f:
        f.write(text.replace("equilibrium_length_m: 0.42 ", "equilibrium_length_m: 0.5  ", 1))
    fk = json.loads(run([vine, "kinematics", "fk", "--robot", "config/robot.yaml"], cwd=elsewhere))
    assert fk["length_m"] == 0.5, fk
    with open(installed_robot, "w") as f:
        f.write(text)

    run([vine, "demo", "--lockstep", "--out", "run"], cwd=elsewhere)
    with open(os.path.join(elsewhere, "run", "summary.json")) as f:
        summary = json.load(f)
    assert summary["calibration"]["ok"] and all(t["reached"] for t in summary["targets"]), summary["targets"]

    exported = json.loads(run([vine, "export", os.path.join("run", "vine.lcmlog"), "--mcap", "run.mcap"], cwd=elsewhere))
    assert exported["model"] and exported["topics"]["/tf"] > 0, exported
    print("ok: installed tools ran from", elsewhere, "targets", summary["targets"])
