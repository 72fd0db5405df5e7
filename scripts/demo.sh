#!/usr/bin/env bash
# `make demo`: report the robot model and the tables, plan the crawl with
# every method, then run the daemon: rspd + rsp-send with the fake robot and
# with the simulated one (rsp-sim-robot, MuJoCo) inside a private network
# namespace (scripts/demo-daemon.sh), one crawl request and one two-at-a-time
# request on each, printing predicted and measured speeds, the physics
# verdict and the snapshot paths. Everything lands in demo-out/.
set -euo pipefail
build=${1:-build}
tables=${2:-tables/default}
echo "== robot model"
"$build/tools/rsp-model" info
echo
echo "== IK of the nominal stance (FR J7 = (0.60, -0.50, -0.60), yaw -90 deg)"
"$build/tools/rsp-kin" ik --limb FR --x 0.60 --y -0.50 --z -0.60 --yaw -1.5707963267948966
echo
echo "== IK lookup tables in $tables"
shopt -s nullglob
files=("$tables"/ik_*.rspt "$tables"/vi_*.policy.rspt)
if [[ ${#files[@]} -eq 0 ]]; then
  echo "no tables found (run: make tables)" >&2
  exit 1
fi
for f in "${files[@]}"; do
  "$build/tools/rsp-precompute" verify "$f" | sed 's/^/  /'
done
echo
echo "== crawl gait, family 3, step height 6 cm, v_max 1 rad/s (all four methods)"
mkdir -p demo-out
for m in vi gradient-vi gradient-heuristic polish; do
  "$build/tools/rsp-crawl" --vmax 1 --method "$m" --tables "$tables" --json \
      --trajectory-out "demo-out/crawl_$m.csv" > "demo-out/crawl_$m.json"
  python3 - "demo-out/crawl_$m.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"  {j['method']:<19} L {j['step_length']:.2f} m  swing {j['t_swing']:.3f} s  shift {j['t_shift']:.3f} s"
      f"  {j['speed_ftmin']:6.2f} ft/min ({j['speed_mps']:.4f} m/s)  planned in {j['planning_seconds']:.1f} s")
PY
done
echo "  trajectories and JSON reports in demo-out/"

echo
echo "== the daemon: rspd + rsp-send with rsp-fake-robot and rsp-sim-robot (MuJoCo), in a private network namespace"
scripts/demo-daemon.sh "$build" "$tables" demo-out
