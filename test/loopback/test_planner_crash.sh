#!/usr/bin/env bash
# Loopback: the planner is a process of its own (rspd-plan, a child of rspd,
# rspd_planproc.h), so a crash in planning cannot end the setpoint stream
# (issue 16, section 2).
#  (a) While a polished crawl (at a speed not seen before, so its step length
#      is scanned first) is being planned, rspd-plan is sent SIGSEGV by its
#      PID: the request ends ABORTED "planner process died (signal 11)", rspd
#      stays up, logs the exit, starts a new planner (another PID), and the
#      next crawl is DONE.
#  (b) While a two-at-a-time plan streams, the planner is killed again: the
#      plan lives in rspd's shared memory, so the gait runs on to DONE, and
#      the next request (after the second restart) is DONE.
#  Throughout, the fake robot sees no setpoint gap over 50 ms and no
#  violation; the heartbeat counts two planner restarts. (c) rspd exits 0 on
#  SIGTERM, its exit record counting two planner restarts.
# With LB_OLD_RSPD=1 (rspd from before the planner process, whose planner is
# a thread) the SIGSEGV goes to rspd's planner thread itself (tgkill; the
# thread found as the one burning CPU while a request is planned): rspd dies
# with it and the stream ends, so the scenario fails (docs/testing.md).
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon
lb_robot
"$SEND" --watch --json --timeout 600 > "$LOG/watch.out" 2>&1 &
PIDS+=("$!")

planner_pid() { pgrep -P "$RSPD_PID" -x rspd-plan || true; }

# The planner thread of an old rspd: the thread with the most CPU time over
# 40 ms (the planner plans; the setpoint loop and the LCM thread idle).
planner_thread() {
  python3 - "$RSPD_PID" << 'PY'
import os, sys, time
pid = sys.argv[1]
def cpu():
    out = {}
    for t in os.listdir("/proc/%s/task" % pid):
        try:
            f = open("/proc/%s/task/%s/stat" % (pid, t)).read().rsplit(")", 1)[1].split()
            out[t] = int(f[11]) + int(f[12])
        except OSError:
            pass
    return out
a = cpu(); time.sleep(0.04); b = cpu()
print(max(b, key=lambda t: b[t] - a.get(t, 0)))
PY
}

segv_planner() {
  if [ -n "${LB_OLD_RSPD:-}" ]; then
    local tid
    tid=$(planner_thread)
    python3 -c 'import ctypes, sys; sys.exit(ctypes.CDLL(None).syscall(234, int(sys.argv[1]), int(sys.argv[2]), 11))' \
      "$RSPD_PID" "$tid" || lb_fail "tgkill of rspd's thread $tid failed"
    echo "old rspd: SIGSEGV sent to its planner thread $tid"
  else
    kill -SEGV "$1"
  fi
}

# the first planner, ready (rsp-send --wait-ready waits for the heartbeat)
"$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --wait-ready 30 --timeout 120 --json \
  > "$LOG/send0.out" 2> "$LOG/send0.err" || lb_fail "the first crawl exited $?"
child1=$(planner_pid)
[ -n "$child1" ] || [ -n "${LB_OLD_RSPD:-}" ] || lb_fail "rspd has no rspd-plan child process"

# (a) killed while it plans a polished crawl
"$SEND" --gait crawl --cycles 1 --vmax 0.7 --wait-ready 30 --timeout 120 --json \
  > "$LOG/send_a.out" 2> "$LOG/send_a.err" &
SA=$!
PIDS+=("$SA")
for ((i = 0; i < 2000; i++)); do
  grep -q '"state": "PLANNING"' "$LOG/send_a.out" 2> /dev/null && break
  sleep 0.005
done
grep -q '"state": "PLANNING"' "$LOG/send_a.out" || lb_fail "the crawl was not being planned within 10 s"
segv_planner "$child1"
set +e
wait "$SA"
rc=$?
set -e
kill -0 "$RSPD_PID" 2> /dev/null || lb_fail "rspd died with its planner"
[ "$rc" = 1 ] || lb_fail "rsp-send exited $rc for a request whose planner died (1: ABORTED): $(tail -n 2 "$LOG/send_a.out")"
python3 - "$LOG/send_a.out" << 'PY' || lb_fail "the crawl's final status: $(tail -n 1 "$LOG/send_a.out")"
import json, sys
st = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
last = st[-1]
assert last["state"] == "ABORTED", last["state"]
assert "planner process died (signal 11)" in last["reason"], last["reason"]
assert not any(s["state"] == "DONE" for s in st)
print("(a) crawl ABORTED: %s (after %s)" % (last["reason"], " ".join(s["state"] for s in st[:-1])))
PY
lb_wait_line "$LOG/requests.jsonl" '"event": "planner_exited".*"signal": 11' 10
"$SEND" --gait crawl --cycles 1 --vmax 1 --wait-ready 60 --timeout 120 --json \
  > "$LOG/send_a2.out" 2> "$LOG/send_a2.err" || lb_fail "the crawl after the restart exited $?: $(tail -n 2 "$LOG/send_a2.out")"
lb_check_status "$LOG/send_a2.out" crawl 20 1 8
child2=$(planner_pid)
[ -n "$child2" ] && [ "$child2" != "$child1" ] || lb_fail "no new planner (before: $child1, now: '${child2}')"

# (b) killed while a two-at-a-time plan streams
"$SEND" --gait two-at-a-time --cycles 4 --vmax 1.3 --wait-ready 30 --timeout 120 --json \
  > "$LOG/send_b.out" 2> "$LOG/send_b.err" &
SB=$!
PIDS+=("$SB")
lb_wait_line "$LOG/send_b.out" '"state": "EXECUTING".*"progress": 0\.[1-9]' 60
segv_planner "$child2"
wait "$SB" || lb_fail "the streaming two-at-a-time exited $? after its planner died: $(tail -n 1 "$LOG/send_b.out")"
lb_check_status "$LOG/send_b.out" two-at-a-time 20 1.3 4
kill -0 "$RSPD_PID" 2> /dev/null || lb_fail "rspd died with its planner"
"$SEND" --gait two-at-a-time --cycles 2 --vmax 1.3 --wait-ready 60 --timeout 120 --json \
  > "$LOG/send_b2.out" 2> "$LOG/send_b2.err" || lb_fail "the request after the second restart exited $?"
child3=$(planner_pid)
[ -n "$child3" ] && [ "$child3" != "$child2" ] || lb_fail "no third planner (before: $child2, now: '${child3}')"

# the heartbeat counts the restarts (one a second: wait for one after the last)
for ((i = 0; i < 50; i++)); do
  grep '"process": "rspd"' "$LOG/watch.out" | tail -n 1 | grep -q '"planner_restarts": 2' && break
  sleep 0.1
done
grep '"process": "rspd"' "$LOG/watch.out" | tail -n 1 | grep -q '"planner_restarts": 2' \
  || lb_fail "the heartbeat does not count 2 planner restarts: $(grep '"process": "rspd"' "$LOG/watch.out" | tail -n 1)"
lb_stop_robot
lb_check_robot 4000
# (c)
kill -TERM "$RSPD_PID"
wait "$RSPD_PID" || lb_fail "rspd exited $? on SIGTERM"
python3 - "$LOG/requests.jsonl" << 'PY' || lb_fail "planner records in the log"
import json, sys
ev = [json.loads(l) for l in open(sys.argv[1])]
exits = [e for e in ev if e.get("event") == "planner_exited"]
starts = [e for e in ev if e.get("event") == "planner_started"]
assert len(exits) == 2 and all(e["signal"] == 11 for e in exits), exits
assert len(starts) == 3 and len({e["pid"] for e in starts}) == 3, starts
assert exits[0]["requests_aborted"] + exits[0]["slots_taken_back"] + exits[0]["starts_failed"] == 1, exits[0]
assert exits[1]["requests_aborted"] == 0 and exits[1]["starts_failed"] == 0, exits[1]
assert "planning_disabled" not in [e.get("event") for e in ev]
ex = [e for e in ev if e.get("event") == "exit"][-1]
assert ex["planner_restarts"] == 2 and ex["planner_records_refused"] == 0, ex
assert ex["plan_slots_locked"] is True, ex
print("planner crashes: 2 exits (signal 11), 3 planners, %d bytes of shared plan slots, locked" % ex["plan_slots_bytes"])
PY
echo "PASS: planner crash loopback"
