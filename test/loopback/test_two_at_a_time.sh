#!/usr/bin/env bash
# Loopback: the two-at-a-time gait, 5 cycles at 1.3 rad/s (the planner picks
# the step length from its sweep): no violation (joint speed, limits, stance
# slip, true ZMP inside the support), the measured speed (median cycle)
# within 2 % of the predicted one.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon
lb_robot
"$SEND" --gait two-at-a-time --cycles 5 --vmax 1.3 --snapshots start --wait-ready 30 --timeout 200 \
  > "$LOG/send.out" 2>&1 || lb_fail "rsp-send two-at-a-time exited $?"
grep -q "DONE" "$LOG/send.out" || lb_fail "no DONE status"
grep -q "gait two-at-a-time" "$LOG/send.out" || lb_fail "not the two-at-a-time gait"
lb_stop_robot
lb_check_robot 5000 0.02
ls "$LOG"/snap_*.png > /dev/null 2>&1 || lb_fail "no snapshot at plan start"
echo "PASS: two-at-a-time loopback"
