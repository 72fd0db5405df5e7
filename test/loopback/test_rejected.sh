#!/usr/bin/env bash
# Loopback: bad requests are rejected with a reason (ranges, NaN/inf, unknown
# enums, missing tables, bad combinations, an acceleration limit above the
# robot's: here rspd --amax 15), the daemon survives all of them and then
# still runs a good request.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon --amax 15
lb_robot
"$SEND" --watch --timeout 30 > "$LOG/watch.out" 2>&1 &
W=$!
PIDS+=("$W")
lb_wait_line "$LOG/watch.out" "rspd" 30
reject() { # expected-reason-word key=value...
  local word=$1
  shift
  out=$("$RAW" --timeout 20 "$@") || lb_fail "no answer to $*"
  case "$out" in
    "REJECTED "*"$word"*) ;;
    *) lb_fail "request $* answered '$out', expected REJECTED with '$word'" ;;
  esac
}
reject "vmax" gait=1 cycles=1 vmax=0
reject "vmax" gait=1 cycles=1 vmax=nan
reject "vmax" gait=2 cycles=1 vmax=inf
reject "vmax" gait=2 cycles=1 vmax=-1
reject "unknown gait" gait=9 cycles=1 vmax=1
reject "unknown gait" gait=0 cycles=1 vmax=1
reject "exactly one" gait=1 cycles=0 vmax=1
reject "exactly one" gait=1 cycles=2 distance=1 vmax=1
reject "cycles" gait=1 cycles=100000 vmax=1
reject "distance" gait=1 distance=nan vmax=1
reject "step_height" gait=1 cycles=1 vmax=1 step_height=5
reject "step_length" gait=2 cycles=1 vmax=1 step_length=-0.1
reject "ik_family" gait=1 cycles=1 vmax=1 ik_family=12
reject "snapshot" gait=1 cycles=1 vmax=1 snapshots=7
reject "unknown crawl cycle 2" gait=1 cycles=1 vmax=1 crawl_cycle=2
reject "unknown crawl cycle -1" gait=3 cycles=1 vmax=1 crawl_cycle=-1
reject "request_id" id=-5 gait=1 cycles=1 vmax=1
reject "no crawl VI table" gait=1 cycles=1 vmax=1 step_height=0.10
reject "family 6" gait=2 cycles=1 vmax=1 ik_family=3
reject "amax 16 rad/s^2 is above the robot's joint-acceleration limit 15" gait=1 cycles=1 vmax=1 amax=16
reject "amax 1000 rad/s^2 is above" gait=2 cycles=1 vmax=1 amax=1000
reject "amax must be" gait=2 cycles=1 vmax=1 amax=nan
reject "amax must be" gait=3 cycles=1 vmax=1 amax=inf
reject "amax must be" gait=1 cycles=1 vmax=1 amax=-1
reject "amax must be" gait=1 cycles=1 vmax=1 amax=0.01
reject "no feasible two-at-a-time gait" gait=2 cycles=1 vmax=1 step_length=0.9
reject "exceed the plan's capacity" gait=2 cycles=1000 vmax=1.3
set +e
"$SEND" --gait crawl --cycles 1 --vmax 1 --amax 16 --timeout 20 > "$LOG/amax.out" 2>&1
rc=$?
"$SEND" --gait crawl --cycles 1 --vmax 1 --amax -1 > "$LOG/amax_arg.out" 2>&1
rca=$?
set -e
[ "$rc" = 1 ] && grep -q "REJECTED (amax 16 rad/s^2 is above" "$LOG/amax.out" \
  || lb_fail "rsp-send --amax 16 against a 15 rad/s^2 robot exited $rc: $(cat "$LOG/amax.out")"
[ "$rca" = 2 ] && grep -q -- "--amax expects" "$LOG/amax_arg.out" || lb_fail "rsp-send --amax -1 exited $rca"
kill -0 "$RSPD_PID" || lb_fail "rspd died"
# a good request after the bad ones; bad ones while it runs do not touch it
"$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --timeout 200 > "$LOG/send.out" 2>&1 &
S=$!
PIDS+=("$S")
lb_wait_line "$LOG/send.out" "EXECUTING" 120
reject "vmax" gait=1 cycles=1 vmax=nan
reject "unknown gait" gait=77 cycles=1 vmax=1
wait "$S" || lb_fail "the running crawl did not complete after bad requests ($?)"
grep -q "DONE (completed)" "$LOG/send.out" || lb_fail "the running crawl was not completed"
lb_stop_robot
lb_check_robot 100
n=$(grep -c '"state": "rejected"' "$LOG/requests.jsonl")
[ "$n" -ge 28 ] || lb_fail "only $n rejections logged"
echo "PASS: rejected requests ($n)"
