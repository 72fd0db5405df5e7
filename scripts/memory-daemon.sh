#!/usr/bin/env bash
# rspd's memory (docs/daemon.md "Processes and memory"): rspd and
# rsp-fake-robot in a private network namespace (never the host's network);
# VmHWM, VmRSS, anonymous and locked-resident memory (smaps_rollup Locked)
# of rspd and of its planner and renderer processes (Locked is proportional: pages shared
# with another process count in part), at idle, after a polished crawl,
# after a two-at-a-time request, and while executing the longest
# two-at-a-time plan a slot holds (the most cycles the daemon's rejection
# names, then a second one into the other slot, then stopped). Usage: memory-daemon.sh BUILD [TABLES_DIR] (default
# tables/default).
set -euo pipefail
BUILD=$(cd "$1" && pwd)
TABLES=$(cd "${2:-tables/default}" && pwd)
SRC=$(cd "$(dirname "$0")/.." && pwd)
if [ -z "${RSP_IN_NETNS:-}" ]; then
  if [ "$(id -u)" = 0 ]; then U="unshare --net"; else U="unshare -rn"; fi
  if ! $U true 2> /dev/null; then
    echo "memory-daemon: skipped: no private network namespace here ($U failed); LCM must not use the host network"
    exit 0
  fi
  RSP_IN_NETNS=1 exec $U bash "$SRC/test/lcm_netns_run.sh" bash "$0" "$BUILD" "$TABLES"
fi
LOG=$(mktemp -d)
PIDS=()
cleanup() { for p in "${PIDS[@]:-}"; do kill -TERM "$p" 2> /dev/null || true; done; wait 2> /dev/null || true; rm -rf "$LOG"; }
trap cleanup EXIT
SEND="$BUILD/tools/rsp-send"
"$BUILD/daemon/rspd" --tables "$TABLES" --log-dir "$LOG" --max-joint-speed 2 > "$LOG/rspd.out" 2> "$LOG/rspd.err" &
D=$!
PIDS+=("$D")
"$BUILD/tools/rsp-fake-robot" --joint-speed-limit 2 > "$LOG/robot.json" 2> "$LOG/robot.err" < /dev/null &
PIDS+=("$!")
mem() {
  local p=$1
  printf '%s: VmHWM %s MB, VmRSS %s MB (anonymous %s MB), locked resident %s MB (proportional)\n' "$2" \
    "$(awk '/^VmHWM/ {print int($2 / 1024)}' "/proc/$p/status")" "$(awk '/^VmRSS/ {print int($2 / 1024)}' "/proc/$p/status")" \
    "$(awk '/^RssAnon/ {print int($2 / 1024)}' "/proc/$p/status")" "$(awk '/^Locked/ {print int($2 / 1024)}' "/proc/$p/smaps_rollup")"
}
both() {
  mem "$D" "rspd, $1"
  for c in $(pgrep -P "$D" -x rspd-plan || true); do mem "$c" "  rspd-plan"; done
  for c in $(pgrep -P "$D" -x rspd-render || true); do mem "$c" "  rspd-render"; done
}
# ready: a stop answered while idle
"$SEND" stop --wait-ready 30 --timeout 30 > "$LOG/ready.out" 2>&1 || echo "rspd not ready: $(tail -1 "$LOG/ready.out")"
both idle
"$SEND" --gait crawl --cycles 1 --vmax 1 --timeout 300 > "$LOG/c.out" 2>&1 || echo "crawl: $(tail -1 "$LOG/c.out")"
both "after a polished crawl"
"$SEND" --gait two-at-a-time --cycles 2 --vmax 1.3 --timeout 300 > "$LOG/t.out" 2>&1 || echo "two-at-a-time: $(tail -1 "$LOG/t.out")"
both "after a two-at-a-time request"
"$SEND" --gait two-at-a-time --cycles 1000 --vmax 1.3 --timeout 300 > "$LOG/t1.out" 2>&1 || true
n=$(grep -o 'at most [0-9]* cycles' "$LOG/t1.out" | tail -1 | awk '{print $3}' || true)
if [ -n "$n" ]; then
  # the longest plan requested in the background, until it is finished,
  # not only moving to its start (staged start: the first EXECUTING status
  # comes before the plan's figures): longest OUT LABEL
  longest() {
    "$SEND" --gait two-at-a-time --cycles "$n" --vmax 1.3 --timeout 900 > "$LOG/$1" 2>&1 &
    PIDS+=("$!")
    for i in $(seq 1 3000); do
      grep -q 'EXECUTING.*gait two-at-a-time, speed [1-9]' "$LOG/$1" && break
      grep -q 'DONE\|REJECTED\|ABORTED' "$LOG/$1" && { echo "$2: $(tail -1 "$LOG/$1")"; break; }
      sleep 0.2
    done
  }
  longest t2.out "the longest plan"
  both "with the longest two-at-a-time plan a slot holds ($n cycles at 1.3 rad/s) built or refused"
  # a second one planned into the other slot while the first executes:
  # both slots hold the longest plan (the first is preempted once it is)
  longest t3.out "the second longest plan"
  both "with both slots holding the longest plan"
  "$SEND" stop --timeout 30 > /dev/null 2>&1 || true
else
  echo "no capacity rejection at 1000 cycles: $(tail -1 "$LOG/t1.out")"
fi
