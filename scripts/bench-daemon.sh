#!/usr/bin/env bash
# `make bench`, daemon part: rspd + rsp-fake-robot in a private network
# namespace (never the host's network), then
#   - request-to-first-setpoint latency: crawl with and without the Ipopt
#     polish, and the two-at-a-time gait (3 runs each; the first run apart
#     from the repeats: the first two-at-a-time request at a limit runs the
#     daemon's shape search, a repeat finds it cached), then one
#     two-at-a-time request at another vmax (a search warm started from the
#     cached shape);
#   - the setpoint stream over 60 s at 500 Hz while a crawl executes: period
#     jitter at the receiver (p50/p99/max) and lost setpoints, the daemon's
#     own wake-up latency and missed deadlines (its exit record);
#   - rspd's CPU use over that minute and its peak memory (VmHWM), and that
#     of its planner and renderer processes (rspd-plan, rspd-render) apart.
# Tables: TABLES_DIR if it holds the default tables, else the loopback
# fixture (built here). Usage: bench-daemon.sh BUILD [TABLES_DIR] [SECONDS]
# [RUNS] (latency runs per request kind, default 3).
set -euo pipefail
BUILD=$(cd "$1" && pwd)
TABLES=${2:-tables/default}
SECS=${3:-60}
RUNS=${4:-3}
SRC=$(cd "$(dirname "$0")/.." && pwd)
if [ -z "${RSP_IN_NETNS:-}" ]; then
  if [ ! -f "$TABLES/ik_family6.rspt" ] || ! ls "$TABLES"/vi_family3_h060.value.rspt > /dev/null 2>&1; then
    bash "$SRC/test/loopback/make_tables.sh" "$BUILD" > /dev/null
    TABLES="$BUILD/test-tables/loopback"
  fi
  TABLES=$(cd "$TABLES" && pwd)
  if [ "$(id -u)" = 0 ]; then U="unshare --net"; else U="unshare -rn"; fi
  if ! $U true 2> /dev/null; then
    echo "bench-daemon: skipped: no private network namespace here ($U failed); LCM must not use the host network"
    exit 0
  fi
  RSP_IN_NETNS=1 exec $U bash "$SRC/test/lcm_netns_run.sh" bash "$0" "$BUILD" "$TABLES" "$SECS" "$RUNS"
fi
LOG=$(mktemp -d)
PIDS=()
cleanup() { for p in "${PIDS[@]:-}"; do kill -TERM "$p" 2> /dev/null || true; done; wait 2> /dev/null || true; rm -rf "$LOG"; }
trap cleanup EXIT
echo "bench-daemon: tables $TABLES"
# the two-at-a-time latency runs at 1.3 rad/s: above the model's 1 rad/s, so
# this robot is declared faster (the paper's study speeds)
"$BUILD/daemon/rspd" --tables "$TABLES" --log-dir "$LOG" --max-joint-speed 2 2> "$LOG/rspd.err" &
D=$!
PIDS+=("$D")
"$BUILD/tools/rsp-fake-robot" --joint-speed-limit 2 > "$LOG/robot.json" 2> "$LOG/robot.err" &
R=$!
PIDS+=("$R")
C="$BUILD/bench/daemon_bench_client"
"$C" latency polish "$RUNS"
"$C" latency no-polish "$RUNS"
"$C" latency two-at-a-time "$RUNS"
"$C" latency two-at-a-time 1 1.0
# a long crawl to stream from while the minute is measured
"$BUILD/tools/rsp-send" --gait crawl --cycles 30 --vmax 1 --no-polish --timeout 600 > "$LOG/send.out" 2>&1 &
S=$!
PIDS+=("$S")
for i in $(seq 1 300); do grep -q EXECUTING "$LOG/send.out" && break; sleep 0.1; done
tick=$(getconf CLK_TCK)
cpu0=$(awk '{print $14 + $15}' "/proc/$D/stat")
t0=$(date +%s.%N)
"$C" jitter "$SECS"
cpu1=$(awk '{print $14 + $15}' "/proc/$D/stat")
t1=$(date +%s.%N)
hwm=$(awk '/VmHWM/ {print $2, $3}' "/proc/$D/status")
rss=$(awk '/VmRSS/ {print $2, $3}' "/proc/$D/status")
python3 -c "import sys; c0,c1,t0,t1,tk=map(float,sys.argv[1:]); print('rspd CPU use over %.0f s: %.1f %% of one core' % (t1-t0, 100*(c1-c0)/tk/(t1-t0)))" \
  "$cpu0" "$cpu1" "$t0" "$t1" "$tick"
echo "rspd memory: peak (VmHWM) $hwm, resident now $rss"
for c in $(pgrep -P "$D" -x rspd-plan || true) $(pgrep -P "$D" -x rspd-render || true); do
  echo "$(cat "/proc/$c/comm") (pid $c) memory: peak (VmHWM) $(awk '/VmHWM/ {print $2, $3}' "/proc/$c/status"), resident now" \
    "$(awk '/VmRSS/ {print $2, $3}' "/proc/$c/status")"
done
"$BUILD/tools/rsp-send" stop --timeout 30 > /dev/null 2>&1 || true
kill -TERM "$D"
wait "$D" || true
python3 - "$LOG/requests.jsonl" << 'PY'
import json, sys
ex = [json.loads(l) for l in open(sys.argv[1]) if '"event": "exit"' in l][-1]
print("rspd setpoint loop: %d setpoints, %d missed deadlines, wake-up latency p50 %.1f us, p99 %.1f us, "
      "max %.1f us, longest step %.1f us, longest publish %.1f us, SCHED_FIFO %s, mlockall %s"
      % (ex["setpoints"], ex["missed_deadlines"], ex["latency_p50_us"], ex["latency_p99_us"],
         ex["latency_max_us"], ex["step_max_us"], ex["publish_max_us"], ex["sched_fifo"], ex["mlockall"]))
PY
