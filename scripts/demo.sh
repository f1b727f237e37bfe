#!/usr/bin/env bash
# The README's main job: sets up, builds, and runs the closed-loop demo on the simulator as
# separate processes (calibrate the image Jacobian at start-up, then grow to a light, Fig. 19;
# lockstep in one process as the fallback), after a short
# kinematics tour (a few configurations as JSON and the 2 m robot's workspace of Fig. 8).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
mkdir -p out
vine=build/bin/vine
echo "== straight, then one sPAM at 1.24 / 3.83 / 6.41 / 9.0 kPa (Fig. 14's range) =="
for p in 0 1.24 3.83 6.41 9.0; do
  $vine kinematics fk --robot config/robot.yaml --alpha 1 --pressures "$p,0,0"
done
echo "== growth at constant pressure: phi and theta/l unchanged (Eqs. 25-26) =="
for a in 0.25 0.5 1.0; do
  $vine kinematics fk --robot config/robot.yaml --alpha "$a" --pressures 3,1,0
done
echo "== Jacobian at the straight configuration =="
$vine kinematics jacobian --robot config/robot.yaml --alpha 1 --pressures 0,0,0
echo "== workspace of the 2 m robot (Fig. 8) =="
$vine kinematics workspace --robot config/robots/robot_2m.yaml --samples 400000 \
  --output out/workspace_2m.ply --plot out/workspace_2m.png
echo "wrote out/workspace_2m.ply and out/workspace_2m.png"
# The main job is the multi-process demo (`vine demo`: five processes over LCM in a private
# network namespace it makes, which needs root). Its result is the result: a miss prints what
# was missed and exits non-zero. Only where no network namespace can be made (not root, or
# unshare(CLONE_NEWNET) refused) do the same nodes run in one process on a simulated clock
# instead (`vine demo --lockstep`, deterministic), and the script says so.
summarise() {
  python3 -c "import json, sys; s=json.load(open(sys.argv[1])); print(json.dumps({k: s[k] for k in ('mode', 'targets', 'calibration_s', 'final_angular_error_deg', 'max_pressure_kpa', 'wall_s') if k in s}, indent=1))" "$1"
}
report_miss() {  # the targets not reached, with their closest approach
  python3 -c "
import json, sys
s = json.load(open(sys.argv[1]))
for t in s.get('targets', []):
    if not t['reached']:
        print(f\"MISSED {t['name']}: closest approach {t['closest_approach_m']:.3f} m\", file=sys.stderr)
if not s.get('calibration', {}).get('ok', False):
    print('the start-up calibration did not succeed', file=sys.stderr)" "$1"
}
can_make_netns() { [ "$(id -u)" -eq 0 ] && unshare --net true 2>/dev/null; }
if can_make_netns; then
  echo "== closed loop: vine demo (separate processes over LCM; grow to a light, Fig. 19) =="
  rm -f out/demo/summary.json
  status=0
  $vine demo --out out/demo > out/demo_stdout.json || status=$?
  if [ -f out/demo/summary.json ]; then summarise out/demo/summary.json; fi
  if [ "$status" -ne 0 ]; then
    echo "the multi-process demo did NOT reach its targets (exit $status): out/demo/summary.json, out/demo/processes/" >&2
    if [ -f out/demo/summary.json ]; then report_miss out/demo/summary.json; fi
    exit "$status"
  fi
  echo "wrote out/demo/summary.json, out/demo/vine.lcmlog, plots in out/demo/, process output in out/demo/processes/"
  exit 0
fi
echo "no private network namespace can be made here (needs root and unshare(CLONE_NEWNET)): the" \
  "multi-process demo cannot run; running the same nodes in one process instead (vine demo --lockstep)" >&2
echo "== closed loop: vine demo --lockstep (grow to a light, Fig. 19) =="
status=0
$vine demo --lockstep --out out/demo_lockstep > out/demo_lockstep_stdout.json || status=$?
summarise out/demo_lockstep/summary.json
if [ "$status" -ne 0 ]; then
  echo "the lockstep demo did NOT reach its targets (exit $status)" >&2
  report_miss out/demo_lockstep/summary.json
  exit "$status"
fi
echo "wrote out/demo_lockstep/summary.json, out/demo_lockstep/vine.lcmlog and plots in out/demo_lockstep/"
