#!/usr/bin/env bash
# The daemon part of `make demo`: in a private network namespace (so LCM's
# multicast never touches the host's network) start rspd on the tables, send
# one crawl request (polished, snapshots at every phase) and one
# two-at-a-time request with rsp-send, each twice: to a fresh fake robot
# (kinematic) and to a fresh simulated robot (rsp-sim-robot, MuJoCo), and
# print the predicted and measured speeds, the violations, the physics
# verdict and the snapshot paths. Logs, snapshots and summaries go to OUT/rspd-log.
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
daemon_up() { # a fresh rspd per request: its world frame and hold pose come from the robot it first hears
  # the two-at-a-time request walks at 1.3 rad/s, above the model's 1 rad/s:
  # this demo robot is declared that fast (rspd --max-joint-speed, and the
  # robots judge against the same --joint-speed-limit)
  "$BUILD/daemon/rspd" --tables "$TABLES" --log-dir "$LOG" --max-joint-speed 2 2>> "$LOG/rspd.err" &
  D=$!
  PIDS+=("$D")
}
daemon_down() {
  kill -TERM "$D"
  wait "$D" || true
}

robot_up() { # name, rsp-fake-robot|rsp-sim-robot: start it and wait for its heartbeat
  # gaps counted over 50 ms, as in the loopback tests (the daemon reports its
  # missed deadlines itself, in its exit line below)
  "$BUILD/tools/$2" --max-gap-ms 50 --joint-speed-limit 2 --summary-out "$LOG/robot_$1.json" > /dev/null 2> "$LOG/robot_$1.err" &
  R=$!
  PIDS+=("$R")
  # The watch output is captured, not piped into grep -q: with pipefail, grep
  # leaving at the first match makes rsp-send's next heartbeat line fail
  # (EPIPE, exit 1) and the check fail although the robot is up.
  local seen
  for i in $(seq 1 20); do
    seen=$("$BUILD/tools/rsp-send" --watch --timeout 1 2> /dev/null || true)
    case "$seen" in *"$2"*) return 0 ;; esac
  done
  echo "demo: $2 did not come up" >&2
  exit 1
}

run() { # name, robot (rsp-fake-robot|rsp-sim-robot), rsp-send arguments...
  local name=$1 robot=$2
  shift 2
  daemon_up
  robot_up "$name" "$robot"
  echo "-- rsp-send $* (robot: $robot)"
  "$BUILD/tools/rsp-send" "$@" --wait-ready 60 --timeout 600 > "$LOG/send_$name.out" 2>&1 || {
    echo "demo: rsp-send failed:" >&2
    tail -5 "$LOG/send_$name.out" >&2
    exit 1
  }
  grep -m1 -E "EXECUTING" "$LOG/send_$name.out" | sed "s/^/   /"
  tail -1 "$LOG/send_$name.out" | sed 's/^/   /'
  kill -TERM "$R"
  wait "$R" || true
  daemon_down
  python3 - "$LOG/robot_$name.json" "$name" "$robot" << 'PY'
import json, sys
j = json.load(open(sys.argv[1]))
p, m = j["predicted_speed_mps"], j["measured_speed_mps"]
ft = 60 / 0.3048
print("   %s: predicted %.2f ft/min (%.4f m/s), measured from the setpoints %.2f ft/min (%.4f m/s), %+.2f %%;"
      % (sys.argv[2], p * ft, p, m * ft, m, 100 * (m / p - 1)))
print("   %d cycles measured, %.3f m walked, %d setpoints, violations %s" %
      (j["cycles_measured"], j["distance"], j["setpoints"], j["violations"]))
if "physics" in j:
    f, c = j["physics"], j["physics"]["cop"]
    verdict = "FELL (%s)" % f["fell_reason"] if f["fell"] else "stood and walked"
    print("   physics (MuJoCo): %s; advance %.3f m against %.3f m planned (%+.2f %%), stance slip %.1f mm,"
          % (verdict, f["advance_simulated_m"], f["advance_planned_m"], 100 * f["advance_error"],
             1e3 * f["stance_slip_max_m"]))
    print("   tilt %.2f / %.2f deg (roll / pitch), peak torque %.0f N m, CoP-ZMP error %.3f +- %.3f m,"
          " CoP %s the support (margin %.1f mm), real-time factor %.2f"
          % (f["max_roll_deg"], f["max_pitch_deg"], f["peak_torque_nm"], c["error_mean_m"], c["error_std_m"],
             "inside" if c["outside_steps"] == 0 else "OUTSIDE", 1e3 * c["min_support_margin_m"],
             j["real_time_factor"]))
PY
}

run crawl rsp-fake-robot --gait crawl --cycles 3 --vmax 1 --snapshots phases
run crawl-sim rsp-sim-robot --gait crawl --cycles 3 --vmax 1
run two-at-a-time rsp-fake-robot --gait two-at-a-time --cycles 4 --vmax 1.3 --snapshots phases
run two-at-a-time-sim rsp-sim-robot --gait two-at-a-time --cycles 4 --vmax 1.3
echo "-- rspd (the last run): $(tail -1 "$LOG/rspd.err")"
echo "-- snapshots (PNG, OSMesa):"
ls "$LOG"/snap_*.png | sed -n "1,3s/^/   /p"
echo "   ... $(ls "$LOG"/snap_*.png | wc -l) in all in $LOG"
echo "-- request log: $LOG/requests.jsonl ($(wc -l < "$LOG/requests.jsonl") lines)"
