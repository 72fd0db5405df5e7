#!/usr/bin/env bash
# Loopback: SIGTERM mid-gait: rspd stops smoothly (the fake robot sees no
# violation), publishes the final status (aborted: shutting down), logs it
# and exits 0.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon
lb_robot
"$SEND" --gait two-at-a-time --cycles 20 --vmax 1.3 --wait-ready 30 --timeout 300 > "$LOG/send.out" 2>&1 &
S=$!
PIDS+=("$S")
lb_wait_line "$LOG/send.out" "EXECUTING.*progress [1-9][0-9]*%" 120
kill -TERM "$RSPD_PID"
set +e
wait "$RSPD_PID"
rc=$?
wait "$S"
rcs=$?
set -e
[ "$rc" = 0 ] || lb_fail "rspd exited $rc on SIGTERM"
[ "$rcs" = 1 ] || lb_fail "rsp-send exited $rcs, expected 1 (aborted)"
grep -q "ABORTED (the daemon is shutting down" "$LOG/send.out" || lb_fail "no final aborted status"
grep -q '"state": "aborted", "reason": "the daemon is shutting down"' "$LOG/requests.jsonl" \
  || lb_fail "the final status is not in the log"
grep -q '"event": "exit"' "$LOG/requests.jsonl" || lb_fail "no exit record"
lb_stop_robot
lb_check_robot 1000
echo "PASS: SIGTERM mid-gait"
