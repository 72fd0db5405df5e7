#!/usr/bin/env bash
# Physics: rspd drives rsp-sim-robot (MuJoCo) through the two-at-a-time gait,
# 4 cycles at 1.62 rad/s and the default acceleration limit (shape from the
# shape table), in a private network namespace: the setpoint stream passes
# the fake robot's judge, and in physics the robot does not fall, advances
# within 3 % of the plan, slips below 5 mm at its stance feet and keeps its
# centre of pressure inside the support.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon
lb_sim_robot
"$SEND" --gait two-at-a-time --cycles 4 --vmax 1.62 --wait-ready 30 --timeout 200 --json \
  > "$LOG/send.out" 2> "$LOG/send.err" || lb_fail "rsp-send two-at-a-time exited $?"
grep -q '"state": "DONE"' "$LOG/send.out" || lb_fail "no DONE status"
lb_stop_robot
lb_check_robot 2000
lb_check_physics 0.03 0.005
kill -TERM "$RSPD_PID"; wait "$RSPD_PID" || lb_fail "rspd exited $? on SIGTERM"
echo "PASS: two-at-a-time in physics"
