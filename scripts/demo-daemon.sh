#!/usr/bin/env bash
# The daemon part of `make demo`: in a private network namespace (so LCM's
# multicast never touches the host's network) start rspd on the tables and a
# fake robot, send one crawl request (polished, snapshots at every phase)
# and one two-at-a-time request with rsp-send, each tracked by a fresh fake
# robot, and print the predicted and measured speeds, the violations and the
# snapshot paths. Logs, snapshots and summaries go to OUT/rspd-log.
# Usage: demo-daemon.sh BUILD TABLES OUT
set -euo pipefail
BUILD=$(cd "$1" && pwd)
TABLES=$(cd "$2" && pwd)
mkdir -p "$3"
OUT=$(cd "$3" && pwd)
SRC=$(cd "$(dirname "$0")/.." && pwd)
if [ -z "${RSP_IN_NETNS:-}" ]; then
  if [ "$(id -u)" = 0 ]; then U="unshare --net"; else U="unshare -rn"; fi
  RSP_IN_NETNS=1 exec $U bash "$SRC/test/lcm_netns_run.sh" bash "$0" "$BUILD" "$TABLES" "$OUT"
fi
LOG="$OUT/rspd-log"
rm -rf "$LOG"
mkdir -p "$LOG"
PIDS=()
cleanup() { for p in "${PIDS[@]:-}"; do kill -TERM "$p" 2> /dev/null || true; done; wait 2> /dev/null || true; }
trap cleanup EXIT
"$BUILD/daemon/rspd" --tables "$TABLES" --log-dir "$LOG" 2> "$LOG/rspd.err" &
D=$!
PIDS+=("$D")

robot_up() { # start a fake robot and wait for its heartbeat
  # gaps counted over 50 ms, as in the loopback tests (the daemon reports its
  # missed deadlines itself, in its exit line below)
  "$BUILD/tools/rsp-fake-robot" --max-gap-ms 50 --summary-out "$LOG/robot_$1.json" > /dev/null 2> "$LOG/robot_$1.err" &
  R=$!
  PIDS+=("$R")
  # The watch output is captured, not piped into grep -q: with pipefail, grep
  # leaving at the first match makes rsp-send's next heartbeat line fail
  # (EPIPE, exit 1) and the check fail although the robot is up.
  local seen
  for i in $(seq 1 20); do
    seen=$("$BUILD/tools/rsp-send" --watch --timeout 1 2> /dev/null || true)
    case "$seen" in *rsp-fake-robot*) return 0 ;; esac
  done
  echo "demo: the fake robot did not come up" >&2
  exit 1
}

run() { # name, rsp-send arguments...
  local name=$1
  shift
  robot_up "$name"
  echo "-- rsp-send $*"
  "$BUILD/tools/rsp-send" "$@" --wait-ready 60 --timeout 600 > "$LOG/send_$name.out" 2>&1 || {
    echo "demo: rsp-send failed:" >&2
    tail -5 "$LOG/send_$name.out" >&2
    exit 1
  }
  grep -m1 -E "EXECUTING" "$LOG/send_$name.out" | sed "s/^/   /"
  tail -1 "$LOG/send_$name.out" | sed 's/^/   /'
  kill -TERM "$R"
  wait "$R" || true
  python3 - "$LOG/robot_$name.json" "$name" << 'PY'
import json, sys
j = json.load(open(sys.argv[1]))
p, m = j["predicted_speed_mps"], j["measured_speed_mps"]
ft = 60 / 0.3048
print("   %s: predicted %.2f ft/min (%.4f m/s), measured by the fake robot %.2f ft/min (%.4f m/s), %+.2f %%;"
      % (sys.argv[2], p * ft, p, m * ft, m, 100 * (m / p - 1)))
print("   %d cycles measured, %.3f m walked, %d setpoints, violations %s" %
      (j["cycles_measured"], j["distance"], j["setpoints"], j["violations"]))
PY
}

run crawl --gait crawl --cycles 3 --vmax 1 --snapshots phases
run two-at-a-time --gait two-at-a-time --cycles 4 --vmax 1.3 --snapshots phases
kill -TERM "$D"
wait "$D" || true
echo "-- rspd: $(tail -1 "$LOG/rspd.err")"
echo "-- snapshots (PNG, OSMesa):"
ls "$LOG"/snap_*.png | sed -n "1,3s/^/   /p"
echo "   ... $(ls "$LOG"/snap_*.png | wc -l) in all in $LOG"
echo "-- request log: $LOG/requests.jsonl ($(wc -l < "$LOG/requests.jsonl") lines)"
