#!/usr/bin/env bash
# Loopback: the fake robot is killed mid-gait: within the watchdog timeout
# the daemon stops the plan, reports it aborted (robot state lost), holds
# position and keeps running; new requests are rejected until the robot
# reports again.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon --watchdog-ms 300
lb_robot
"$SEND" --gait crawl --cycles 20 --vmax 1 --no-polish --wait-ready 30 --timeout 300 > "$LOG/send.out" 2>&1 &
S=$!
PIDS+=("$S")
lb_wait_line "$LOG/send.out" "EXECUTING" 120
sleep 1
kill -KILL "$ROBOT_PID"
wait "$ROBOT_PID" 2> /dev/null || true
set +e
wait "$S"
rc=$?
set -e
[ "$rc" = 1 ] || lb_fail "rsp-send exited $rc, expected 1 (aborted)"
grep -q "ABORTED (robot state lost" "$LOG/send.out" || lb_fail "no watchdog abort reported"
kill -0 "$RSPD_PID" || lb_fail "rspd died"
out=$("$RAW" --timeout 20 gait=1 cycles=1 vmax=1) || lb_fail "no answer without a robot"
case "$out" in "REJECTED "*"not reporting"*) ;; *) lb_fail "request without a robot: '$out'" ;; esac
"$SEND" --watch --timeout 3 > "$LOG/watch.out" 2>&1 || true
grep -q "rspd" "$LOG/watch.out" || lb_fail "rspd heartbeat gone after the watchdog"
echo "PASS: watchdog"
