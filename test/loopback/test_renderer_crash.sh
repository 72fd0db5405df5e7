#!/usr/bin/env bash
# Loopback: the snapshot renderer is a process of its own (rspd-render, a
# child of rspd), so a crash in it cannot end the setpoint stream. A 3-cycle
# crawl with snapshots at every phase; after the second PNG the renderer is
# sent SIGSEGV by its PID (found as rspd's child): the fake robot sees no
# setpoint gap over 50 ms and no violation, the crawl ends DONE, rspd logs
# the renderer's exit (signal 11) and a new renderer (another PID), PNGs
# are written after the crash, and the exit record counts one restart.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon
lb_robot
"$SEND" --gait crawl --cycles 3 --vmax 1 --snapshots phases --wait-ready 30 --timeout 200 --json \
  > "$LOG/send.out" 2> "$LOG/send.err" &
SEND_PID=$!
PIDS+=("$SEND_PID")
# mid-gait: after the second PNG (the first is at plan start)
for ((i = 0; i < 1200; i++)); do
  [ "$(grep -c '"event": "snapshot",' "$LOG/requests.jsonl" 2> /dev/null)" -ge 2 ] && break
  sleep 0.1
done
[ "$(grep -c '"event": "snapshot",' "$LOG/requests.jsonl")" -ge 2 ] || lb_fail "fewer than 2 snapshots in 120 s"
child=$(pgrep -P "$RSPD_PID" -x rspd-render || true)
[ -n "$child" ] || lb_fail "rspd has no renderer child process"
kill -SEGV "$child"
lb_wait_line "$LOG/requests.jsonl" '"event": "renderer_exited".*"signal": 11' 10
wait "$SEND_PID" || lb_fail "rsp-send crawl exited $? after the renderer crashed"
grep -q '"state": "DONE"' "$LOG/send.out" || lb_fail "no DONE status"
lb_check_status "$LOG/send.out" crawl 20 1 8
kill -0 "$RSPD_PID" 2> /dev/null || lb_fail "rspd died with its renderer"
child2=$(pgrep -P "$RSPD_PID" -x rspd-render || true)
[ -n "$child2" ] && [ "$child2" != "$child" ] || lb_fail "no new renderer (before: $child, now: '${child2}')"
lb_stop_robot
lb_check_robot 4000
kill -TERM "$RSPD_PID"; wait "$RSPD_PID" || lb_fail "rspd exited $? on SIGTERM"
python3 - "$LOG/requests.jsonl" "$LOG" <<'PY' || lb_fail "snapshot records around the crash"
import json, os, sys
ev = [json.loads(l) for l in open(sys.argv[1])]
names = [e.get("event") for e in ev]
crash = names.index("renderer_exited")
before = [e for e in ev[:crash] if e.get("event") == "snapshot"]
after = [e for e in ev[crash:] if e.get("event") == "snapshot"]
starts = [e for e in ev if e.get("event") == "renderer_started"]
assert len(before) >= 1 and len(after) >= 3, ("snapshots before/after the crash", len(before), len(after))
assert all(os.path.getsize(e["path"]) > 1000 for e in before + after), "a logged PNG is missing or tiny"
assert len(starts) == 2 and starts[0]["pid"] != starts[1]["pid"], starts
assert "snapshots_disabled" not in names, "snapshots were disabled"
ex = [e for e in ev if e.get("event") == "exit"][-1]
assert ex["renderer_restarts"] == 1, ex
assert ex["snapshots"] == len(before) + len(after), (ex["snapshots"], len(before), len(after))
print("renderer crash: %d PNGs before, %d after; %d unanswered at the crash; stream unbroken"
      % (len(before), len(after), ev[crash]["unanswered"]))
PY
echo "PASS: renderer crash loopback"
