#!/usr/bin/env bash
# Physics: rspd drives rsp-sim-robot (MuJoCo) through a crawl of 2 cycles at
# 1 rad/s with the polish, in a private network namespace: the setpoint
# stream passes the fake robot's judge, and in physics the robot does not
# fall, advances within 3 % of the plan, slips below 5 mm at its stance feet
# and keeps its centre of pressure inside the support.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon
lb_sim_robot
"$SEND" --gait crawl --cycles 2 --vmax 1 --wait-ready 30 --timeout 300 --json \
  > "$LOG/send.out" 2> "$LOG/send.err" || lb_fail "rsp-send crawl exited $?"
grep '"state": "DONE"' "$LOG/send.out" | grep -q '"polished": true' || lb_fail "the crawl was not polished"
lb_stop_robot
lb_check_robot 5000
lb_check_physics 0.03 0.005
kill -TERM "$RSPD_PID"; wait "$RSPD_PID" || lb_fail "rspd exited $? on SIGTERM"
echo "PASS: crawl in physics"
