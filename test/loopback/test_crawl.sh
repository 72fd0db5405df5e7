#!/usr/bin/env bash
# Loopback: rspd + rsp-fake-robot + rsp-send, a crawl of 3 cycles at 1 rad/s
# (the daemon's default acceleration limit) with the Ipopt polish and
# snapshots at every phase: rsp-send exits 0, the status carries the limit
# in force, the limit use and the eight phase times, the fake robot sees no
# violation and measures the predicted speed within 2 %, snapshots and the
# request log are written. A repeat at the same limits takes the step length
# the first request's scan chose (logged as cached) and plans the same speed.
set -euo pipefail
source "$2/test/loopback/common.sh"
source "$2/test/support/check_png.sh"
lb_init "$@"
lb_daemon
lb_robot
"$SEND" --gait crawl --cycles 3 --vmax 1 --snapshots phases --wait-ready 30 --timeout 200 --json \
  > "$LOG/send.out" 2> "$LOG/send.err" || lb_fail "rsp-send crawl exited $?"
grep -q '"state": "DONE"' "$LOG/send.out" || lb_fail "no DONE status"
grep '"state": "DONE"' "$LOG/send.out" | grep -q '"polished": true' || lb_fail "the crawl was not polished"
lb_check_status "$LOG/send.out" crawl 20 1 8
lb_stop_robot
lb_check_robot 5000 0.02
n=$(ls "$LOG"/snap_*.png 2> /dev/null | wc -l)
[ "$n" -ge 8 ] || lb_fail "only $n snapshots"
check_png "$(ls "$LOG"/snap_*.png | head -1)" 1000 || lb_fail "the snapshot is not a proper PNG"
grep -q '"state": "done"' "$LOG/requests.jsonl" || lb_fail "the request log lacks the done state"
lb_robot
"$SEND" --gait crawl --cycles 1 --vmax 1 --wait-ready 30 --timeout 200 --json \
  > "$LOG/repeat.out" 2> "$LOG/repeat.err" || lb_fail "rsp-send repeat exited $?"
grep -q '"event": "crawl_length".*"cached": false' "$LOG/requests.jsonl" || lb_fail "no scanned crawl_length event"
grep -q '"event": "crawl_length".*"cached": true' "$LOG/requests.jsonl" || lb_fail "the repeat did not use the cache"
python3 - "$LOG/send.out" "$LOG/repeat.out" <<'PY' || lb_fail "the repeat planned another crawl"
import json, sys
done = [[json.loads(l) for l in open(p) if '"state": "DONE"' in l][-1] for p in sys.argv[1:]]
assert done[0]["step_length"] == done[1]["step_length"], (done[0]["step_length"], done[1]["step_length"])
assert done[0]["speed_mps"] == done[1]["speed_mps"], (done[0]["speed_mps"], done[1]["speed_mps"])
PY
lb_stop_robot
lb_check_robot 500
kill -TERM "$RSPD_PID"; wait "$RSPD_PID" || lb_fail "rspd exited $? on SIGTERM"
grep -q '"event": "exit"' "$LOG/requests.jsonl" || lb_fail "no exit record"
echo "PASS: crawl loopback ($n snapshots)"
