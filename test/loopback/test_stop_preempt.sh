#!/usr/bin/env bash
# Loopback: a crawl is preempted by a two-at-a-time request (smooth stop,
# then the new plan), which is then stopped by `rsp-send stop`; statuses say
# so, and the fake robot sees no jump (no velocity, slip or support
# violation) through both stops.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon
lb_robot
"$SEND" --gait crawl --cycles 20 --vmax 1 --no-polish --wait-ready 30 --timeout 300 > "$LOG/send1.out" 2>&1 &
S1=$!
PIDS+=("$S1")
lb_wait_line "$LOG/send1.out" "EXECUTING.*progress [1-9][0-9]*%" 120
"$SEND" --gait two-at-a-time --cycles 20 --vmax 1.3 --timeout 300 > "$LOG/send2.out" 2>&1 &
S2=$!
PIDS+=("$S2")
set +e
wait "$S1"
rc1=$?
set -e
[ "$rc1" = 1 ] || lb_fail "the preempted crawl's rsp-send exited $rc1, expected 1 (aborted)"
grep -q "ABORTED (preempted by request" "$LOG/send1.out" || lb_fail "the crawl was not reported preempted"
lb_wait_line "$LOG/send2.out" "EXECUTING.*progress [1-9][0-9]*%" 120
"$SEND" stop --timeout 60 > "$LOG/stop.out" 2>&1 || lb_fail "rsp-send stop exited $?"
set +e
wait "$S2"
rc2=$?
set -e
[ "$rc2" = 1 ] || lb_fail "the stopped gait's rsp-send exited $rc2, expected 1"
grep -q "ABORTED (stopped by request" "$LOG/send2.out" || lb_fail "the two-at-a-time gait was not reported stopped"
sleep 1 # a second of holding after the stop, still checked by the fake robot
lb_stop_robot
lb_check_robot 1000
echo "PASS: preemption and stop"
