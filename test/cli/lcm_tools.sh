#!/usr/bin/env bash
# rsp-send and rsp-fake-robot: every bad-argument case exits 2 with a
# one-line message (and never opens LCM: each such run also carries
# --lcm-url memq://, which cannot touch a network); an unusable URL exits 1;
# then, inside a private network namespace (test/lcm_netns_run.sh, the only
# place udpm is used), the fake robot's heartbeat is seen by `rsp-send
# --watch` (readiness by heartbeat, never by sleep), SIGTERM makes it print a
# JSON summary with zero setpoints, and requests with no daemon time out
# (exit 3) saying that no daemon answered.
# Usage: lcm_tools.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
SRC=$2
SEND="$BUILD/tools/rsp-send"
ROBOT="$BUILD/tools/rsp-fake-robot"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Outside the namespace even a URL-less LCM instance must stay in-process.
export LCM_DEFAULT_URL=memq://
[ -x "$SEND" ] && [ -x "$ROBOT" ] || fail "tools not built"

# --- argument errors: exit 2, one line "PROG: ..." on stderr, nothing on stdout
expect() { # code tool args...
  local want=$1 tool=$2; shift 2
  local name; name=$(basename "$tool")
  set +e; timeout 10 "$tool" "$@" > "$TMP/out" 2> "$TMP/err"; local got=$?; set -e
  [ "$got" = "$want" ] || fail "$name $* exited $got, expected $want: $(cat "$TMP/err")"
  [ -s "$TMP/err" ] || fail "$name $* printed no message"
  if [ "$want" = 2 ]; then
    [ "$(wc -l < "$TMP/err")" = 1 ] || fail "$name $* printed more than one line: $(cat "$TMP/err")"
    grep -q "^$name: " "$TMP/err" || fail "$name $*: message does not start with '$name: '"
    [ ! -s "$TMP/out" ] || fail "$name $* wrote to stdout"
  fi
}
M=(--lcm-url memq://)
expect 2 "$SEND" "${M[@]}"
expect 2 "$SEND" --gait walk --cycles 1 --vmax 1 "${M[@]}"
grep -q "crawl, two-at-a-time or auto" "$TMP/err" || fail "bad --gait message does not list the gaits"
expect 2 "$SEND" --gait crawl --vmax 1 "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --distance 2 --vmax 1 "${M[@]}"
grep -q "exclusive" "$TMP/err" || fail "--cycles with --distance: message does not say they are exclusive"
expect 2 "$SEND" --gait crawl --cycles 0 --vmax 1 "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1.5 --vmax 1 "${M[@]}"
expect 2 "$SEND" --gait crawl --distance 0 --vmax 1 "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 0 "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax nan "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --family 9 "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --step-height -0.06 "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --step-length abc "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --snapshots all "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --timeout 0 "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --wait-ready -1 "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --bogus "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --lcm-url ""
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --lcm-url
expect 2 "$SEND" stop --vmax 1 "${M[@]}"
expect 2 "$SEND" --watch --gait crawl "${M[@]}"
expect 2 "$SEND" --watch --wait-ready 1 "${M[@]}"
expect 2 "$SEND" --watch stop "${M[@]}"
expect 2 "$SEND" reset-robot --robot-id 0 "${M[@]}"
expect 2 "$SEND" reset-robot --robot-id 12x "${M[@]}"
expect 2 "$SEND" --gait crawl --cycles 1 --vmax 1 --robot-id 5 "${M[@]}"
expect 2 "$ROBOT" --joint-accel-limit 0 "${M[@]}"
expect 2 "$ROBOT" --rate 0 "${M[@]}"
expect 2 "$ROBOT" --rate abc "${M[@]}"
expect 2 "$ROBOT" --slip-tol 0 "${M[@]}"
expect 2 "$ROBOT" --zmp-margin 5 "${M[@]}"
expect 2 "$ROBOT" --summary-out "" "${M[@]}"
expect 2 "$ROBOT" --bogus "${M[@]}"
expect 2 "$ROBOT" --lcm-url
"$SEND" --help | grep -q "rsp-send --watch" || fail "rsp-send --help"
"$ROBOT" --help | grep -q "summary-out" || fail "rsp-fake-robot --help"
# lcm_create failing (an unknown provider; no network involved): exit 1.
expect 1 "$SEND" --watch --timeout 1 --lcm-url bogus://x
grep -q "cannot create an LCM instance for bogus://x" "$TMP/err" || fail "rsp-send: lcm_create failure message"
expect 1 "$ROBOT" --lcm-url bogus://x
grep -q "cannot create an LCM instance for bogus://x" "$TMP/err" || fail "rsp-fake-robot: lcm_create failure message"
# In-process memq:// has no daemon: the request times out.
expect 3 "$SEND" --gait crawl --cycles 1 --vmax 1 --timeout 0.6 --lcm-url memq://
grep -q "no daemon answered" "$TMP/err" || fail "memq timeout: message does not say no daemon answered"

# --- inside a private network namespace (udpm only there) ---------------------
if [ "$(id -u)" = 0 ]; then UNSHARE=(unshare --net); else UNSHARE=(unshare -rn); fi
if ! "${UNSHARE[@]}" true 2> "$TMP/unshare.err"; then
  fail "cannot create a private network namespace with '${UNSHARE[*]}' ($(cat "$TMP/unshare.err")); this test needs root or unprivileged user namespaces"
fi
"${UNSHARE[@]}" bash "$SRC/test/lcm_netns_run.sh" bash -c '
set -euo pipefail
B=$1; T=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
case "${LCM_DEFAULT_URL:-}" in udpm://*ttl=0) ;; *) fail "the wrapper did not set LCM_DEFAULT_URL";; esac
"$B/rsp-fake-robot" --summary-out "$T/summary.json" > "$T/robot.json" 2> "$T/robot.err" &
FR=$!
trap '"'"'kill -TERM $FR 2> /dev/null || true; wait $FR 2> /dev/null || true'"'"' EXIT
# Readiness by heartbeat: the watch must hear the fake robot, by its pid.
"$B/rsp-send" --watch --timeout 3 > "$T/watch.txt" || fail "rsp-send --watch exited $?"
grep -q "^rsp-fake-robot pid $FR " "$T/watch.txt" || fail "no heartbeat of rsp-fake-robot (pid $FR) in 3 s: $(cat "$T/watch.txt" "$T/robot.err")"
"$B/rsp-send" --watch --timeout 1.5 --json --lcm-url "$LCM_DEFAULT_URL" > "$T/watch.jsonl" || fail "rsp-send --watch --json failed"
python3 - "$T/watch.jsonl" "$FR" <<'"'"'PY'"'"' || fail "heartbeat JSON lines wrong"
import json, re, sys
beats = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
mine = [b for b in beats if b["process"] == "rsp-fake-robot" and b["pid"] == int(sys.argv[2])]
assert mine, beats
b = mine[-1]
assert re.fullmatch("[0-9a-f]{64}", b["model_hash"]), b
assert b["state"] == "none" and b["tables"] == [] and b["setpoints"] == 0 and b["robot_states"] > 0, b
PY
# With no daemon, a request and a stop time out (exit 3) and say why.
set +e
"$B/rsp-send" --gait crawl --cycles 1 --vmax 1 --timeout 2 > "$T/send.out" 2> "$T/send.err"; rc=$?
set -e
[ "$rc" = 3 ] || fail "rsp-send with no daemon exited $rc, expected 3: $(cat "$T/send.err")"
grep -q "no daemon answered" "$T/send.err" || fail "rsp-send timeout message: $(cat "$T/send.err")"
set +e
"$B/rsp-send" stop --wait-ready 1 > "$T/stop.out" 2> "$T/stop.err"; rc=$?
set -e
[ "$rc" = 3 ] || fail "rsp-send stop --wait-ready with no daemon exited $rc, expected 3"
grep -q "no heartbeat from rspd" "$T/stop.err" || fail "rsp-send --wait-ready message: $(cat "$T/stop.err")"
# SIGTERM by pid: the summary.
kill -TERM $FR
set +e; wait $FR; rc=$?; set -e
trap - EXIT
[ "$rc" = 0 ] || fail "rsp-fake-robot exited $rc after SIGTERM: $(cat "$T/robot.err")"
python3 - "$T/robot.json" "$T/summary.json" <<'"'"'PY'"'"' || fail "rsp-fake-robot summary wrong: $(cat "$T/robot.json")"
import json, sys
j = json.load(open(sys.argv[1]))
assert json.load(open(sys.argv[2])) == j, "--summary-out differs from stdout"
assert j["setpoints"] == 0, j
assert j["violations"] == {"velocity": 0, "joint_limit": 0, "slip": 0, "support": 0, "gaps": 0, "accel": 0}, j
assert j["peak_joint_accel"] == 0, j
assert j["measured_speed_mps"] is None and j["average_speed_mps"] is None and j["predicted_speed_mps"] is None, j
assert j["distance"] == 0 and j["duration"] == 0 and j["cycles_measured"] == 0, j
PY
' inner "$BUILD/tools" "$TMP" || fail "the namespace scenario failed"
echo "lcm_tools.sh: OK"
