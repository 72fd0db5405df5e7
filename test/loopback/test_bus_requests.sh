#!/usr/bin/env bash
# Loopback, trust in requests (issue rows 4-8): rspd at the model's own
# joint-speed limit (1 rad/s) rejects a 20 rad/s request naming the limit;
# requests with utime 1, -1 or INT64_MAX are rejected as stale; a finished
# request replayed after 70 other ids is not executed again (a replay below
# the sender's mark is rejected, the sender's last id is answered as
# handled); the same id with another payload is rejected; a STOP that reuses
# the running request's id stops the robot; 70 other ids during a gait do
# not evict its statuses (DONE carries its progress and speed).
set -euo pipefail
source "$2/test/loopback/common.sh"
LB_VMAX=1
lb_init "$@"
lb_daemon
lb_robot
"$SEND" --watch --timeout 60 > "$LOG/watch.out" 2>&1 &
PIDS+=("$!")
lb_wait_line "$LOG/watch.out" "rspd" 30
answer() { "$RAW" --timeout 20 "$@" || lb_fail "no answer to $*"; }
expect() { # pattern, send_raw arguments...
  local pat=$1
  shift
  local out
  out=$(answer "$@")
  case "$out" in $pat) ;; *) lb_fail "request $* answered '$out', expected '$pat'" ;; esac
}
# row 4: the robot's limit, not the request's
expect "REJECTED vmax 20 rad/s is above the robot's joint-speed limit 1 rad/s*" sender=op id=10 gait=1 cycles=1 vmax=20
# row 5: utimes far from the daemon's clock
expect "REJECTED stale request*" sender=op id=11 gait=1 cycles=1 vmax=1 utime=1
expect "REJECTED stale request*" sender=op id=12 gait=1 cycles=1 vmax=1 utime=-1
expect "REJECTED stale request*" sender=op id=13 gait=1 cycles=1 vmax=1 utime=9223372036854775807
expect "REJECTED stale request*" sender=op id=14 gait=1 cycles=1 vmax=1 utime_offset=-60
# row 6: a finished request, replayed after 70 other ids, is never executed twice
expect "DONE*" --timeout 120 sender=op id=100 gait=1 cycles=1 vmax=1 polish=0
for i in $(seq 101 170); do answer sender=op id=$i gait=1 cycles=1 vmax=0 > /dev/null; done
for i in $(seq 1 70); do answer sender=other$i id=$i gait=1 cycles=1 vmax=0 > /dev/null; done
expect "REJECTED replayed request: id 100 is behind op's last request 170*" sender=op id=100 gait=1 cycles=1 vmax=1 polish=0
expect "REJECTED*already handled*" sender=other1 id=1 gait=1 cycles=1 vmax=0
expect "REJECTED request id 170 of op reused with a different request*" sender=op id=170 gait=1 cycles=2 vmax=1
n=$(grep -c "\"request_id\": 100, \"state\": \"accepted\"" "$LOG/requests.jsonl" || true)
[ "$n" = 1 ] || lb_fail "request 100 accepted $n times"
# row 7: a STOP reusing the running request's id is honoured
answer --first sender=op id=200 gait=1 cycles=20 vmax=1 polish=0 > "$LOG/long.out"
lb_wait_line "$LOG/requests.jsonl" '"request_id": 200, "state": "executing"' 60
out=$(answer sender=op id=200 gait=4)
case "$out" in DONE* | ABORTED*) ;; *) lb_fail "stop by the running id answered '$out'" ;; esac
lb_wait_line "$LOG/requests.jsonl" '"request_id": 200, "state": "aborted"' 10
# row 8: more than 64 other ids during a gait do not evict its statuses
# (first the 70 senders above must age out: a store full of senders seen
# within the clock tolerance refuses new ones, by design)
sleep 11
"$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --timeout 200 --json > "$LOG/gait.out" 2>&1 &
G=$!
PIDS+=("$G")
lb_wait_line "$LOG/gait.out" '"state": "EXECUTING"' 60
for i in $(seq 1 70); do answer sender=flood id=$i gait=1 cycles=1 vmax=0 > /dev/null; done
flooded=$(grep -c '"state": "EXECUTING"' "$LOG/gait.out")
wait "$G" || lb_fail "the gait under the flood: $(tail -n 2 "$LOG/gait.out")"
python3 - "$LOG/gait.out" "$flooded" << 'PY' || lb_fail "the gait's statuses under the flood"
import json, sys
st = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
done = [j for j in st if j["state"] == "DONE"]
assert done and done[-1]["progress"] == 1 and done[-1]["speed_mps"] > 0, done[-1:]
assert sum(1 for j in st if j["state"] == "EXECUTING") > int(sys.argv[2]), "the 2 Hz statuses stopped"
PY
kill -0 "$RSPD_PID" || lb_fail "rspd died"
lb_stop_robot
lb_check_robot 1000
echo "PASS: bus requests (limits, stale utimes, replays, reused ids, stop by the running id, status flood)"
