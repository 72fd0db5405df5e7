#!/usr/bin/env bash
# Loopback, trust in robot states (issue rows 1-3): before any robot, a
# state with q = 10 rad (limits +-2.6) is refused and nothing is streamed;
# the fake robot that follows is held where it stands. Mid-gait, a second
# publisher (another robot id) and a spoofer of the followed id with a
# frozen setpoint echo are alarms, never signs of life: when the robot is
# killed the gait is aborted by the watchdog at once. A robot restarted in
# its nominal stance (after an operator's reset-robot) is held where it
# stands, not driven to where the last one stopped, and walks from there.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon --watchdog-ms 300
"$SEND" --watch --json --timeout 300 > "$LOG/watch.out" 2>&1 &
PIDS+=("$!")
lb_wait_line "$LOG/watch.out" '"process": "rspd"' 30
beat() { grep '"process": "rspd"' "$LOG/watch.out" | tail -n 1; }
field() { beat | python3 -c "import json, sys; print(json.load(sys.stdin)['$1'])"; }
# row 1: an implausible state is no robot
"$STATE" --q 10 --seconds 1.5 --rate 50 --robot-id 99
sleep 1.2 # two heartbeats
[ "$(field setpoints)" = 0 ] || lb_fail "setpoints streamed to an implausible robot: $(beat)"
[ "$(field robot_states_refused)" -gt 10 ] || lb_fail "implausible states not counted: $(beat)"
[ "$(field robot_id)" = 0 ] || lb_fail "an implausible robot was followed: $(beat)"
grep -q '"event": "robot_state", "kind": "refused", "reason": "robot state: FR q1 = 10.0000 rad is outside' \
  "$LOG/requests.jsonl" || lb_fail "no refusal logged"
lb_robot
"$SEND" --gait crawl --cycles 20 --vmax 1 --no-polish --wait-ready 30 --timeout 300 > "$LOG/send.out" 2>&1 &
S=$!
PIDS+=("$S")
lb_wait_line "$LOG/send.out" "EXECUTING" 120
sleep 1
# row 2: a second source and a spoofer with a frozen echo while the real robot walks
followed=$(field robot_id)
"$STATE" --robot-id 4242 --rate 20 --seconds 4 &
R1=$!
PIDS+=("$R1")
"$STATE" --robot-id "$followed" --echo 1 --rate 20 --seconds 4 &
R2=$!
PIDS+=("$R2")
sleep 1
kill -KILL "$ROBOT_PID"
wait "$ROBOT_PID" 2> /dev/null || true
t0=$(date +%s.%N)
set +e
wait "$S"
rc=$?
set -e
dt=$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$(date +%s.%N)")
[ "$rc" = 1 ] && grep -q "ABORTED (robot state lost" "$LOG/send.out" || lb_fail "rsp-send exited $rc without the abort"
python3 -c "import sys; assert float(sys.argv[1]) < 3.0, sys.argv[1]" "$dt" || lb_fail "abort took $dt s after the kill"
sleep 1.2
[ "$(field robot_alarms)" -gt 5 ] || lb_fail "the second source and the spoofer raised no alarms: $(beat)"
grep -q '"kind": "alarm", "reason": "a second robot' "$LOG/requests.jsonl" || lb_fail "no second-robot alarm logged"
grep -q '"kind": "alarm", "reason": "stale setpoint echo' "$LOG/requests.jsonl" || lb_fail "no echo alarm logged"
grep -q '"event": "robot_lost"' "$LOG/requests.jsonl" || lb_fail "no robot_lost record"
# row 3: a robot restarted in N1 is held where it stands and walks from there
# (once the rogues are gone: a reset follows the next plausible state, whoever
# sends it, so the operator resets with the bus quiet and checks robot_id)
wait "$R1" "$R2"
lb_robot
"$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --wait-ready 30 --timeout 200 > "$LOG/again.out" 2>&1 \
  || lb_fail "the restarted robot's request: $(tail -n 3 "$LOG/again.out")"
lb_stop_robot
lb_check_robot 1000 # no velocity or limit violation: the stream started at its own pose
grep -q '"event": "robot_reset"' "$LOG/requests.jsonl" || lb_fail "no robot_reset record"
kill -0 "$RSPD_PID" || lb_fail "rspd died"
echo "PASS: bus robot (implausible state, second source, frozen echo, restart)"
