#!/usr/bin/env bash
# Loopback: rspd + rsp-fake-robot + rsp-send, a crawl of 3 cycles at 1 rad/s
# (the daemon's default acceleration limit) with the Ipopt polish and
# snapshots at every phase: rsp-send exits 0, the status carries the limit
# in force, the limit use and the eight phase times, the fake robot sees no
# violation and measures the predicted speed within 2 %, snapshots and the
# request log are written. The crawl at the robot's limits takes the step
# length rspd's start-up scan chose (logged as cached); one at 0.8 rad/s
# scans its own, and its distance (0.65 m, between the swing's span and the
# moving cycle's stride) takes one cycle. A crawl asked in the paper's cycle
# walks a stride of its step length, slower, from its own scan.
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
# the move to the start began before the plan was finished (staged start),
# and the finished plan starts exactly there
python3 - "$LOG/send.out" "$LOG/requests.jsonl" <<'PY' || lb_fail "the staged start"
import json, sys
st = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
ex = [s for s in st if s["state"] == "EXECUTING"]
assert ex and ex[0]["speed_mps"] == 0 and ex[-1]["speed_mps"] > 0, [(s["state"], s["speed_mps"]) for s in st]
staged = [json.loads(l) for l in open(sys.argv[2]) if '"staged_plan"' in l]
assert len(staged) == 1 and staged[0]["start_gap"] == 0, staged
PY
lb_stop_robot
lb_check_robot 5000 0.02
n=$(ls "$LOG"/snap_*.png 2> /dev/null | wc -l)
[ "$n" -ge 8 ] || lb_fail "only $n snapshots"
check_png "$(ls "$LOG"/snap_*.png | head -1)" 1000 || lb_fail "the snapshot is not a proper PNG"
grep -q '"state": "done"' "$LOG/requests.jsonl" || lb_fail "the request log lacks the done state"
lb_robot
"$SEND" --gait crawl --distance 0.65 --vmax 0.8 --wait-ready 30 --timeout 200 --json \
  > "$LOG/other.out" 2> "$LOG/other.err" || lb_fail "rsp-send at 0.8 rad/s exited $?"
python3 - "$LOG/requests.jsonl" "$LOG/send.out" "$LOG/other.out" <<'PY' || lb_fail "the step-length cache or the distance"
import json, sys
log = [json.loads(l) for l in open(sys.argv[1])]
warm = [e for e in log if e.get("event") == "crawl_length_warm" and e["vmax"] == 1 and abs(e["step_height"] - 0.06) < 1e-9]
assert len(warm) == 1, warm
used = [e for e in log if e.get("event") == "crawl_length"]
assert [(e["vmax"], e["cached"]) for e in used] == [(1, True), (0.8, False)], used
assert used[0]["step_length"] == warm[0]["step_length"], (used[0], warm[0])
done = [json.loads(l) for l in open(sys.argv[2]) if '"state": "DONE"' in l][-1]
assert abs(done["step_length"] - warm[0]["step_length"]) < 1e-9, (done, warm[0])
# the distance in whole cycles of the body's advance (the stride, longer
# than the step length in the moving cycle)
other = [json.loads(l) for l in open(sys.argv[3]) if '"state": "DONE"' in l][-1]
stride = other["speed_mps"] * other["duration"] / other["cycles"]
assert abs(other["stride"] - stride) < 1e-6, (other["stride"], stride)
assert other["step_length"] < 0.65 < stride, (other["step_length"], stride)
assert other["cycles"] == 1, (other["cycles"], stride)
PY
lb_stop_robot
lb_check_robot 500
lb_robot
"$SEND" --gait crawl --cycles 1 --vmax 1 --cycle paper --no-polish --wait-ready 30 --timeout 200 --json \
  > "$LOG/paper.out" 2> "$LOG/paper.err" || lb_fail "rsp-send --cycle paper exited $?"
python3 - "$LOG/paper.out" "$LOG/send.out" "$LOG/requests.jsonl" <<'PY' || lb_fail "the paper's cycle"
import json, sys
done = lambda f: [json.loads(l) for l in open(f) if '"state": "DONE"' in l][-1]
p, m = done(sys.argv[1]), done(sys.argv[2])
assert abs(p["stride"] - p["step_length"]) < 1e-9, (p["stride"], p["step_length"])
assert m["stride"] > m["step_length"] and p["speed_mps"] < 0.8 * m["speed_mps"], (p, m)
used = [e for e in (json.loads(l) for l in open(sys.argv[3])) if e.get("event") == "crawl_length"]
assert used[-1]["vmax"] == 1 and used[-1]["cached"] is False, used[-1]  # not the moving cycle's scan
PY
lb_stop_robot
lb_check_robot 500
kill -TERM "$RSPD_PID"; wait "$RSPD_PID" || lb_fail "rspd exited $? on SIGTERM"
grep -q '"event": "exit"' "$LOG/requests.jsonl" || lb_fail "no exit record"
echo "PASS: crawl loopback ($n snapshots)"
