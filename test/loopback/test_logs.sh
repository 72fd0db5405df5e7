#!/usr/bin/env bash
# Loopback, rspd's request log (issue 16 rows 10-11). The log dir is a 64 kB
# tmpfs in a mount namespace of this test's own; after rspd's start it is
# filled up. Two bad requests and a crawl with snapshots at every phase are
# answered as usual; every line of the log is whole JSON; the heartbeat
# counts the log's write errors, the records dropped and the snapshot
# failures, and the crawl's DONE status its own lost records and failed
# snapshots. Once space returns, the next record written is a log_resumed
# record, and the dropped counts in the log add up to the heartbeat's. Then
# 20,000 bad requests at 12,500/s: each gets its REJECTED status, the log
# grows by at most 1 MB and still accounts for every rejection (a record or
# a count in a summary).
set -euo pipefail
if [ -z "${LB_LOGS_MOUNTNS:-}" ]; then
  # inside in_netns.sh's network namespace: a private mount namespace too
  LB_LOGS_MOUNTNS=1 exec unshare --mount --propagation private bash "$0" "$@"
fi
source "$2/test/loopback/common.sh"
lb_init "$@"
FLOOD="$BUILD/test/rsp_test_send_flood"
FULL="$TMP/full"
mkdir -p "$FULL"
mount -t tmpfs -o size=64k tmpfs "$FULL" || lb_fail "cannot mount a 64 kB tmpfs in the test's mount namespace"
logs_cleanup() {
  cp "$FULL/requests.jsonl" "$LOG/full_requests.jsonl" 2> /dev/null || true
  umount -l "$FULL" 2> /dev/null || true
  lb_cleanup
}
trap logs_cleanup EXIT

"$SEND" --watch --json --timeout 600 > "$LOG/watch.out" 2>&1 &
PIDS+=("$!")
# beat PID FIELD: FIELD of the last heartbeat of rspd PID
beat() {
  grep "\"pid\": $1," "$LOG/watch.out" | grep '"process": "rspd"' | tail -n 1 \
    | python3 -c "import json, sys; print(json.load(sys.stdin)['$2'])"
}
# beats_after PID SEQ: waits (30 s at most) for a heartbeat of PID after SEQ
beats_after() {
  local i
  for ((i = 0; i < 300; i++)); do
    [ "$(beat "$1" seq 2> /dev/null || echo 0)" -gt "$2" ] && return 0
    sleep 0.1
  done
  lb_fail "no heartbeat of rspd $1 after seq $2"
}
# every_line_json FILE: every line parses and the file ends with a newline
every_line_json() {
  python3 - "$1" << 'PY' || lb_fail "$1 has a line that is not whole JSON"
import json, sys
data = open(sys.argv[1], "rb").read()
assert data.endswith(b"\n"), "the log ends mid-line: %r" % data[-80:]
for n, line in enumerate(data.decode("utf-8").split("\n")[:-1], 1):
    try:
        json.loads(line)
    except ValueError as e:
        raise SystemExit("line %d: %s: %r" % (n, e, line[:200]))
PY
}

# --- a full log dir
lb_daemon --log-dir "$FULL"
lb_wait_line "$LOG/watch.out" "\"process\": \"rspd\", \"pid\": $RSPD_PID," 30
lb_robot
lb_wait_line "$FULL/requests.jsonl" '"event": "start"' 10
dd if=/dev/zero of="$FULL/filler" bs=1k 2> /dev/null || true
[ "$(df --output=avail -k "$FULL" | tail -n 1 | tr -d ' ')" = 0 ] || lb_fail "the log dir is not full: $(df -k "$FULL")"
for args in "gait=1 cycles=1 vmax=0" "gait=9 cycles=1 vmax=1"; do
  # shellcheck disable=SC2086
  out=$("$RAW" --timeout 20 $args) || lb_fail "no answer to $args on a full disk"
  case "$out" in REJECTED*) ;; *) lb_fail "$args answered '$out'" ;; esac
done
"$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --snapshots phases --json --timeout 200 > "$LOG/crawl.out" 2>&1 \
  || lb_fail "the crawl on a full disk: $(tail -n 2 "$LOG/crawl.out")"
# the crawl's last snapshots render after its DONE: wait until two heartbeats agree
seq0=$(beat "$RSPD_PID" seq)
beats_after "$RSPD_PID" "$seq0"
for ((i = 0; i < 30; i++)); do
  a=$(beat "$RSPD_PID" snapshot_failures 2> /dev/null || echo none)
  beats_after "$RSPD_PID" "$(beat "$RSPD_PID" seq)"
  [ "$(beat "$RSPD_PID" snapshot_failures 2> /dev/null || echo none)" = "$a" ] && break
done
every_line_json "$FULL/requests.jsonl"
errors=$(beat "$RSPD_PID" log_write_errors)
dropped=$(beat "$RSPD_PID" log_records_dropped)
snapfail=$(beat "$RSPD_PID" snapshot_failures)
[ "$errors" -gt 0 ] && [ "$dropped" -gt 0 ] || lb_fail "log write errors not in the heartbeat: errors $errors, dropped $dropped"
[ "$snapfail" -gt 0 ] || lb_fail "snapshot failures not in the heartbeat ($snapfail)"
python3 - "$LOG/crawl.out" << 'PY' || lb_fail "the crawl's DONE: $(grep DONE "$LOG/crawl.out")"
import json, sys
done = [j for j in (json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")) if j["state"] == "DONE"][-1]
assert done["snapshot_failures"] >= 1 and done["log_records_lost"] >= 1, done
print("crawl DONE on a full disk: %d snapshot failures, %d log records lost"
      % (done["snapshot_failures"], done["log_records_lost"]))
PY
n_full=$(wc -l < "$FULL/requests.jsonl")
echo "full disk: $errors write errors, $dropped records dropped, $snapfail snapshot failures; $n_full whole lines"

# --- space returns
rm -f "$FULL/filler"
out=$("$RAW" --timeout 20 gait=1 cycles=1 vmax=0 id=777001) || lb_fail "no answer once space returned"
lb_wait_line "$FULL/requests.jsonl" '"request_id": 777001, "state": "rejected"' 10
seq0=$(beat "$RSPD_PID" seq)
beats_after "$RSPD_PID" "$seq0"
every_line_json "$FULL/requests.jsonl"
python3 - "$FULL/requests.jsonl" "$(beat "$RSPD_PID" log_records_dropped)" << 'PY' || lb_fail "no log_resumed record, or counts differ"
import json, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
resumed = [i for i, r in enumerate(recs) if r.get("event") == "log_resumed"]
assert resumed, "no log_resumed record"
total = sum(recs[i]["dropped"] for i in resumed)
assert total == int(sys.argv[2]), ("dropped in the log", total, "in the heartbeat", sys.argv[2])
mine = [i for i, r in enumerate(recs) if r.get("request_id") == 777001]
assert mine and mine[0] > resumed[0], "the request after space returned is not logged after log_resumed"
r = recs[resumed[0]]
print("space back: log_resumed says %d dropped (%s), %d in all, as the heartbeat" % (r["dropped"], r["error"], total))
PY
lb_stop_robot
kill -TERM "$RSPD_PID"
wait "$RSPD_PID" || lb_fail "rspd exited $? after the full disk"
grep -q '"event": "exit".*"log_write_errors": [1-9]' "$FULL/requests.jsonl" || lb_fail "no exit record with the write errors"
python3 - "$FULL/requests.jsonl" << 'PY'
import json, sys
e = [json.loads(l) for l in open(sys.argv[1]) if '"event": "exit"' in l][-1]
print("exit record: %d write errors, %d of them short writes cut off again, %d records dropped, %d snapshot failures"
      % (e["log_write_errors"], e["log_short_writes"], e["log_records_dropped"], e["snapshot_failures"]))
PY

# --- a flood of 20,000 bad requests (the issue's: in 1.6 s)
mkdir -p "$LOG/flood"
lb_daemon --log-dir "$LOG/flood"
lb_wait_line "$LOG/flood/requests.jsonl" '"event": "start"' 30
lb_wait_line "$LOG/watch.out" "\"process\": \"rspd\", \"pid\": $RSPD_PID," 30
size0=$(stat -c %s "$LOG/flood/requests.jsonl")
"$FLOOD" --count 20000 --rate 12500 --timeout 120 > "$LOG/flood.json" 2> "$LOG/flood.err" \
  || lb_fail "not every flood request was answered REJECTED: $(cat "$LOG/flood.json" "$LOG/flood.err")"
seq0=$(beat "$RSPD_PID" seq)
beats_after "$RSPD_PID" "$((seq0 + 1))" # two heartbeats: the last window's summary is due
kill -TERM "$RSPD_PID"
wait "$RSPD_PID" || lb_fail "rspd exited $? after the flood"
every_line_json "$LOG/flood/requests.jsonl"
python3 - "$LOG/flood/requests.jsonl" "$size0" "$LOG/flood.json" << 'PY' || lb_fail "the flood's log"
import json, os, sys
path, size0 = sys.argv[1], int(sys.argv[2])
flood = json.load(open(sys.argv[3]))
recs = [json.loads(l) for l in open(path)]
# what rspd wrote after its start record, up to its exit record
grown = sum(len(l.encode()) for l in open(path)) - size0
exit_rec = [r for r in recs if r.get("event") == "exit"][-1]
full = sum(1 for r in recs if r.get("state") == "rejected")
summed = sum(k["count"] for r in recs if r.get("event") == "rejections" for k in r["kinds"]) + \
         sum(r["other_kinds_count"] for r in recs if r.get("event") == "rejections")
assert flood["rejected"] == 20000, flood
assert grown <= 1048576, ("log growth", grown)
assert full + summed >= exit_rec["rejected"] >= 20000, ("logged", full, summed, "rejected", exit_rec["rejected"])
print("flood: %d requests in %.2f s (%d resent), all REJECTED; log +%d bytes (%d full records, %d counted in %d "
      "summaries); rspd rejected %d" % (flood["sent"], flood["seconds"], flood["resent"], grown, full, summed,
      sum(1 for r in recs if r.get("event") == "rejections"), exit_rec["rejected"]))
PY
echo "PASS: logs (whole lines on a full disk, errors counted, resumed with the dropped count, flood aggregated)"
