#!/usr/bin/env bash
# The daemon's soak (`make bench-soak`): rspd and rsp-fake-robot in a private
# network namespace, gait requests back to back for SECS seconds (default
# 600): a polished crawl cycle, an unpolished one, three two-at-a-time
# cycles at 1.3 rad/s, a stop in the middle of a crawl, in turn. Prints the
# requests served, rspd's missed deadlines and wake-up latency (its exit
# record), its peak memory, the fake robot's verdict, and what a stall
# witness on each CPU and the kernel's steal time saw of the machine itself
# (a virtual machine's CPU taken away stops rspd too). Nothing is asserted
# on time: the figures are for the issue's targets (<= 1 missed deadline in
# 10 minutes, wake-up p99 <= 200 us on an idle machine).
# Usage: scripts/bench-soak.sh BUILD [TABLES] [SECS]
set -euo pipefail
BUILD=$(cd "$1" && pwd)
TABLES=${2:-tables/default}
SECS=${3:-600}
SRC=$(cd "$(dirname "$0")/.." && pwd)
if [ -z "${RSP_IN_NETNS:-}" ]; then
  TABLES=$(cd "$TABLES" && pwd)
  if [ "$(id -u)" = 0 ]; then U="unshare --net"; else U="unshare -rn"; fi
  if ! $U true 2> /dev/null; then
    echo "bench-soak: skipped: no private network namespace here ($U failed); LCM must not use the host network"
    exit 0
  fi
  RSP_IN_NETNS=1 exec $U bash "$SRC/test/lcm_netns_run.sh" bash "$0" "$BUILD" "$TABLES" "$SECS"
fi
LOG=$(mktemp -d)
PIDS=()
cleanup() { for p in "${PIDS[@]:-}"; do kill -TERM "$p" 2> /dev/null || true; done; wait 2> /dev/null || true; rm -rf "$LOG"; }
trap cleanup EXIT
"$BUILD/daemon/rspd" --tables "$TABLES" --log-dir "$LOG" --max-joint-speed 2 2> "$LOG/rspd.err" &
D=$!
PIDS+=("$D")
"$BUILD/tools/rsp-fake-robot" --joint-speed-limit 2 --summary-out "$LOG/robot.json" > /dev/null 2> "$LOG/robot.err" &
R=$!
PIDS+=("$R")
SEND="$BUILD/tools/rsp-send"
# A stall witness per CPU: a plain process that sleeps 2 ms at a time and
# notes every wake-up more than 30 ms late. On an otherwise idle machine
# nothing on the machine delays it that long, so such a stall is the CPU
# itself taken away (the hypervisor, a VM's host), which delays rspd's
# setpoint loop as well and is not a fault of rspd's.
steal0=$(awk '/^cpu / {print $9}' /proc/stat)
for cpu in $(python3 -c 'import os; print(" ".join(map(str, sorted(os.sched_getaffinity(0)))))'); do
  python3 - "$cpu" > "$LOG/witness$cpu" << 'PY' &
import os, sys, time
os.sched_setaffinity(0, {int(sys.argv[1])})
last = time.monotonic()
while True:
    time.sleep(0.002)
    now = time.monotonic()
    if now - last > 0.03:
        print("%.6f %.1f" % (now, 1e3 * (now - last)), flush=True)
    last = now
PY
  PIDS+=("$!")
done
"$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --wait-ready 60 --timeout 300 > /dev/null 2>&1 \
  || { echo "bench-soak: the first request failed"; cat "$LOG/rspd.err"; exit 1; }
n=1
fails=0
end=$(( $(date +%s) + SECS ))
while [ "$(date +%s)" -lt "$end" ]; do
  case $(( n % 4 )) in
    0) "$SEND" --gait crawl --cycles 1 --vmax 1 --timeout 300 > /dev/null 2>&1 || fails=$((fails + 1)) ;;
    1) "$SEND" --gait crawl --cycles 1 --vmax 1 --no-polish --timeout 300 > /dev/null 2>&1 || fails=$((fails + 1)) ;;
    2) "$SEND" --gait two-at-a-time --cycles 3 --vmax 1.3 --timeout 300 > /dev/null 2>&1 || fails=$((fails + 1)) ;;
    3) "$SEND" --gait crawl --cycles 2 --vmax 1 --no-polish --timeout 300 > /dev/null 2>&1 &
       s=$!
       sleep 3
       "$SEND" stop --timeout 30 > /dev/null 2>&1 || fails=$((fails + 1))
       wait "$s" || true ;;
  esac
  n=$((n + 1))
done
hwm=$(awk '/VmHWM/ {print $2, $3}' "/proc/$D/status")
lck=$(awk '/VmLck/ {print $2, $3}' "/proc/$D/status")
kids=$(pgrep -P "$D" || true)
kid_hwm=""
for k in $kids; do kid_hwm="$kid_hwm $(awk '/VmHWM/ {print $2 $3}' "/proc/$k/status" 2> /dev/null || true)"; done
kill -TERM "$D"
wait "$D" || true
kill -TERM "$R"
wait "$R" || true
steal1=$(awk '/^cpu / {print $9}' /proc/stat)
for w in "$LOG"/witness*; do
  cpu=${w##*witness}
  awk -v cpu="$cpu" '{n++; if ($2 > m) m = $2} END {printf "stall witness on CPU %s: %d stalls over 30 ms, longest %.1f ms\n", cpu, n, m}' "$w"
done
echo "CPU time stolen from this machine (/proc/stat steal): $(( (steal1 - steal0) * 10 )) ms over the soak"
echo "bench-soak: $n requests back to back over $SECS s ($fails not as expected)"
kid_note=""
[ -n "$kid_hwm" ] && kid_note=", child processes at peak:$kid_hwm"
echo "rspd memory: peak (VmHWM) $hwm, locked $lck$kid_note"
python3 - "$LOG/requests.jsonl" "$LOG/robot.json" << 'PY'
import json, sys
ex = [json.loads(l) for l in open(sys.argv[1]) if '"event": "exit"' in l][-1]
print("rspd setpoint loop over the soak: %d setpoints, %d missed deadlines, wake-up latency p50 %.1f us, "
      "p99 %.1f us, max %.1f us, longest step %.1f us, SCHED_FIFO %s, mlockall %s"
      % (ex["setpoints"], ex["missed_deadlines"], ex["latency_p50_us"], ex["latency_p99_us"],
         ex["latency_max_us"], ex["step_max_us"], ex["sched_fifo"], ex["mlockall"]))
try:
    rb = json.load(open(sys.argv[2]))
    print("fake robot: %d setpoints, violations %s" % (rb["setpoints"], rb["violations"]))
except (OSError, ValueError, KeyError) as e:
    print("fake robot: no summary (%s)" % e)
PY
