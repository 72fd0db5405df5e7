#!/usr/bin/env bash
# Loopback: the daemon part of `make bench` (scripts/bench-daemon.sh) runs
# to the end on the loopback tables, with one latency run per request kind
# and a 3 s stream: every figure line is printed and the stream arrives
# with no setpoint lost. It checks that the benchmark works (its client once
# waited for an idle daemon while the stream it measures was a gait in
# execution), not how fast anything is.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
RSP_IN_NETNS=1 bash "$SRC/scripts/bench-daemon.sh" "$BUILD" "$TABLES" 3 1 > "$LOG/bench.out" 2> "$LOG/bench.err" \
  || lb_fail "bench-daemon.sh exited $?"
for what in "request-to-first-setpoint (polish" "request-to-first-setpoint (no-polish" \
            "request-to-first-setpoint (two-at-a-time" "setpoint stream at the receiver" \
            "rspd CPU use" "rspd memory" "rspd setpoint loop"; do
  grep -qF "$what" "$LOG/bench.out" || lb_fail "no line \"$what\" in the benchmark's output"
done
grep -q "setpoint stream at the receiver over 3 s: [1-9][0-9]* setpoints.* 0 lost" "$LOG/bench.out" \
  || lb_fail "the setpoint stream lost setpoints or was empty: $(grep 'setpoint stream' "$LOG/bench.out")"
echo "PASS: daemon benchmark loopback"
