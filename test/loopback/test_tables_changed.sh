#!/usr/bin/env bash
# Loopback: table files changed in place under a running rspd (issue 16, row
# 9). rspd runs on a copy of the loopback tables; while a crawl walks, the
# IK table is truncated and the VI policy rewritten in place with a
# self-loop at one slice's start and an out-of-range next state at
# another's (checksums resealed, so only the policy is wrong). rspd keeps
# streaming without a gap (the fake robot counts none), ends the gait DONE,
# plans a new crawl and a two-at-a-time gait from its own copies (DONE, the
# crawl the same as before), then, with the policy overwritten by garbage,
# one more crawl (DONE), and exits 0 within 5 s of a SIGTERM sent while a
# polished crawl is planned (ABORTED). The start record's table hashes are
# those of the original files.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
T="$TMP/tables"
mkdir "$T"
cp "$TABLES"/* "$T/"
payload_sha() { python3 -c 'import hashlib, sys; print(hashlib.sha256(open(sys.argv[1], "rb").read()[2048:]).hexdigest())' "$1"; }
orig_sha=$(payload_sha "$T/vi_family3_h060.policy.rspt")
TABLES="$T"
lb_daemon
lb_robot
"$SEND" --gait crawl --cycles 2 --vmax 1 --no-polish --wait-ready 30 --timeout 200 > "$LOG/send1.out" 2>&1 &
S=$!
PIDS+=("$S")
lb_wait_line "$LOG/send1.out" "EXECUTING.*progress [1-9][0-9]*%" 120

# Mid-gait: the IK table cut to 1000 bytes, the policy patched in place.
truncate -s 1000 "$T/ik_family6.rspt"
python3 - "$T/vi_family3_h060.policy.rspt" selfloop << 'PY'
import hashlib, struct, sys
path, how = sys.argv[1], sys.argv[2]
with open(path, "rb") as f:
    b = bytearray(f.read())
H = 2048
n_len = struct.unpack_from("<I", b, 160 + 32)[0]  # dimension 0 (L) count, tables/FORMAT.md
records = (len(b) - H) // 8
slice_ = records // n_len
if how == "garbage":
    for i in range(H, len(b)):
        b[i] = (i * 131 + 7) & 0xFF
else:
    starts = [i for i in range(records) if struct.unpack_from("<I", b, H + 8 * i + 4)[0] & 2]
    assert len(starts) >= 2, starts
    struct.pack_into("<i", b, H + 8 * starts[0], starts[0] % slice_)  # next = itself
    struct.pack_into("<i", b, H + 8 * starts[1], 1 << 30)           # next far outside the slice
    b[96:128] = hashlib.sha256(b[H:]).digest()
    b[128:160] = bytes(32)
    b[128:160] = hashlib.sha256(b[:H]).digest()
with open(path, "r+b") as f:  # in place: same inode, no truncation
    f.write(b)
PY
[ "$(payload_sha "$T/vi_family3_h060.policy.rspt")" != "$orig_sha" ] || lb_fail "the policy was not changed"

set +e
wait "$S"
rc=$?
set -e
[ "$rc" = 0 ] || lb_fail "the walking crawl did not end DONE (rsp-send exited $rc): $(tail -n 3 "$LOG/send1.out")"
kill -0 "$RSPD_PID" 2> /dev/null || lb_fail "rspd died"

# New requests: planned from the copies loaded at start.
"$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --wait-ready 30 --timeout 120 --json \
  > "$LOG/send2.out" 2> "$LOG/send2.err" || lb_fail "the crawl after the change exited $?: $(tail -n 2 "$LOG/send2.out")"
"$SEND" --gait two-at-a-time --cycles 2 --vmax 1.3 --wait-ready 30 --timeout 120 --json \
  > "$LOG/send3.out" 2> "$LOG/send3.err" || lb_fail "the two-at-a-time after the change exited $?: $(tail -n 2 "$LOG/send3.out")"
python3 - "$T/vi_family3_h060.policy.rspt" garbage << 'PY'
import sys
path = sys.argv[1]
with open(path, "r+b") as f:
    n = len(f.read())
    f.seek(0)
    f.write(bytes((i * 131 + 7) & 0xFF for i in range(n)))
PY
"$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --wait-ready 30 --timeout 120 --json \
  > "$LOG/send4.out" 2> "$LOG/send4.err" || lb_fail "the crawl after the garbage exited $?: $(tail -n 2 "$LOG/send4.out")"
python3 - "$LOG/send2.out" "$LOG/send4.out" << 'PY' || lb_fail "the crawls after the change differ"
import json, sys
done = [[json.loads(l) for l in open(p) if '"state": "DONE"' in l][-1] for p in sys.argv[1:]]
assert done[0]["step_length"] == done[1]["step_length"] > 0, [d["step_length"] for d in done]
assert done[0]["speed_mps"] == done[1]["speed_mps"] > 0, [d["speed_mps"] for d in done]
print("crawls after the change: L %.3f m, %.5f m/s" % (done[0]["step_length"], done[0]["speed_mps"]))
PY
grep -q "\"vi_family3_h060.policy.rspt\", \"sha256\": \"$orig_sha\"" "$LOG/requests.jsonl" \
  || lb_fail "the start record lacks the policy's payload hash as loaded"

# SIGTERM while a polished crawl is being planned (or has just started):
# rspd exits 0 within 5 s, the request ends ABORTED.
"$SEND" --gait crawl --cycles 1 --vmax 1 --wait-ready 30 --timeout 60 > "$LOG/send5.out" 2>&1 &
S=$!
PIDS+=("$S")
lb_wait_line "$LOG/send5.out" "PLANNING" 30
t0=$(date +%s%N)
kill -TERM "$RSPD_PID"
for ((i = 0; i < 50; i++)); do
  kill -0 "$RSPD_PID" 2> /dev/null || break
  sleep 0.1
done
kill -0 "$RSPD_PID" 2> /dev/null && lb_fail "rspd still running 5 s after SIGTERM"
set +e
wait "$RSPD_PID"
rc=$?
set -e
[ "$rc" = 0 ] || lb_fail "rspd exited $rc on SIGTERM"
echo "rspd exited $(( ($(date +%s%N) - t0) / 1000000 )) ms after SIGTERM"
set +e
wait "$S"
rcs=$?
set -e
[ "$rcs" = 1 ] || lb_fail "the request planned at SIGTERM: rsp-send exited $rcs, expected 1 (aborted)"
grep -q "ABORTED (the daemon is shutting down" "$LOG/send5.out" || lb_fail "no ABORTED status for the request planned at SIGTERM"
lb_stop_robot
lb_check_robot 3000
echo "PASS: tables changed under rspd"
