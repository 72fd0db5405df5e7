#!/usr/bin/env bash
# Physics: one rspd, two simulated robots in turn. The first walks a crawl
# cycle and is stopped away from where it started; the second starts in N1
# (after reset-robot). rspd must hold the second where it stands, not servo
# it into the first one's last pose (which threw it over, roll 180 deg, when
# the hold was kept streaming), and the second then walks two-at-a-time
# cycles without falling, advancing as planned.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon
lb_sim_robot
"$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --wait-ready 30 --timeout 300 > "$LOG/first.out" 2>&1 \
  || lb_fail "the first robot's crawl: $(tail -n 2 "$LOG/first.out")"
lb_stop_robot
cp "$LOG/robot.json" "$LOG/first.json"
lb_sim_robot
"$SEND" --gait two-at-a-time --cycles 2 --vmax 1.3 --wait-ready 30 --timeout 200 > "$LOG/second.out" 2>&1 \
  || lb_fail "the second robot's request: $(tail -n 2 "$LOG/second.out")"
lb_stop_robot
lb_check_physics 0.03 0.005
python3 - "$LOG/robot.json" << 'PY' || lb_fail "the second robot: $(cat "$LOG/robot.json")"
import json, sys
j = json.load(open(sys.argv[1]))
p = j["physics"]
assert p["max_roll_deg"] < 5 and p["max_pitch_deg"] < 5, (p["max_roll_deg"], p["max_pitch_deg"])
assert j["violations"]["velocity"] == 0 and j["violations"]["joint_limit"] == 0, j["violations"]
PY
grep -q '"event": "robot_reset"' "$LOG/requests.jsonl" || lb_fail "no robot_reset record"
echo "PASS: a restarted robot in physics"
