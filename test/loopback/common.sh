# Shared by the loopback scenarios (sourced; runs inside the private network
# namespace set up by in_netns.sh). Usage in a scenario:
#   source "$SRC/test/loopback/common.sh"; lb_init "$@"
# Every process started here is remembered by PID and ended by PID at exit.

lb_init() {
  BUILD=$1
  SRC=$2
  TABLES="$BUILD/test-tables/loopback"
  RSPD="$BUILD/daemon/rspd"
  ROBOT="$BUILD/tools/rsp-fake-robot"
  SEND="$BUILD/tools/rsp-send"
  RAW="$BUILD/test/rsp_test_send_raw"
  STATE="$BUILD/test/rsp_test_send_state"
  TMP=$(mktemp -d)
  LOG="$TMP/log"
  mkdir -p "$LOG"
  PIDS=()
  trap lb_cleanup EXIT
  [ -f "$TABLES/ik_family6.rspt" ] || lb_fail "loopback tables missing (the loopback_tables fixture builds them)"
  [ -n "${LCM_DEFAULT_URL:-}" ] || lb_fail "not inside lcm_netns_run.sh"
}

lb_fail() {
  echo "FAIL: $*" >&2
  for f in "$LOG"/*.err "$LOG"/*.out; do
    [ -s "$f" ] && { echo "--- $f" >&2; tail -n 15 "$f" >&2; }
  done
  exit 1
}

lb_cleanup() {
  local p
  for p in "${PIDS[@]:-}"; do
    [ -n "$p" ] && kill -TERM "$p" 2> /dev/null || true
  done
  for p in "${PIDS[@]:-}"; do
    [ -n "$p" ] && wait "$p" 2> /dev/null || true
  done
  [ -n "${LB_KEEP:-}" ] && cp -r "$LOG" "$LB_KEEP" 2> /dev/null; rm -rf "$TMP"
}

# The robot's joint-speed limit of the scenarios (rspd --max-joint-speed and
# the robots' --joint-speed-limit): above the model's 1 rad/s, since the
# scenarios walk at the paper's study speeds; a scenario may set LB_VMAX.
LB_VMAX=${LB_VMAX:-2}
# The robots' joint-acceleration limit (--joint-accel-limit): rspd's default
# bound, so every setpoint is judged against it or its own lower amax.
LB_AMAX=${LB_AMAX:-20}

# lb_daemon [ARGS...]: rspd in the background; RSPD_PID
lb_daemon() {
  "$RSPD" --tables "$TABLES" --log-dir "$LOG" --max-joint-speed "$LB_VMAX" "$@" > "$LOG/rspd.out" 2> "$LOG/rspd.err" &
  RSPD_PID=$!
  PIDS+=("$RSPD_PID")
}

# lb_robot: the fake robot in the background; ROBOT_PID, summary in $LOG/robot.json
lb_robot() {
  # 50 ms gaps allowed: on the 2-vCPU CI machine even the SCHED_FIFO loop was
  # seen stalled for 10-20 ms (the daemon counts those missed deadlines; make
  # bench reports them); a lost setpoint still counts at once
  "$ROBOT" --max-gap-ms 50 --joint-speed-limit "$LB_VMAX" --joint-accel-limit "$LB_AMAX" --summary-out "$LOG/robot.json" "$@" \
    > "$LOG/robot.out" 2> "$LOG/robot.err" &
  ROBOT_PID=$!
  PIDS+=("$ROBOT_PID")
  lb_follow_new_robot
}

# A robot started after another: rspd follows one robot identity until an
# operator resets it, so reset it for the new one (the first needs none).
lb_follow_new_robot() {
  if [ -n "${LB_HAD_ROBOT:-}" ]; then
    "$SEND" reset-robot --wait-ready 30 --timeout 30 > "$LOG/reset.out" 2>&1 || lb_fail "reset-robot: $(cat "$LOG/reset.out")"
  fi
  LB_HAD_ROBOT=1
}

# lb_sim_robot [ARGS...]: the MuJoCo robot (rsp-sim-robot) in the background in
# place of the fake robot; ROBOT_PID, summary in $LOG/robot.json
lb_sim_robot() {
  "$BUILD/tools/rsp-sim-robot" --max-gap-ms 50 --joint-speed-limit "$LB_VMAX" --joint-accel-limit "$LB_AMAX" --summary-out "$LOG/robot.json" "$@" \
    > "$LOG/robot.out" 2> "$LOG/robot.err" &
  ROBOT_PID=$!
  PIDS+=("$ROBOT_PID")
  lb_follow_new_robot
}

# lb_check_physics ADVANCE_TOL SLIP_MAX: the simulated robot did not fall, its
# advance is within ADVANCE_TOL (relative) of the plan's, stance slip below
# SLIP_MAX m, the centre of pressure never left the support
lb_check_physics() {
  python3 - "$LOG/robot.json" "$1" "$2" << 'PY' || lb_fail "physics: $(cat "$LOG/robot.json")"
import json, sys
j = json.load(open(sys.argv[1]))
p, tol, slip = j["physics"], float(sys.argv[2]), float(sys.argv[3])
assert not p["fell"], ("fell", p["fell_time_s"], p["fell_reason"])
assert p["advance_planned_m"] > 0.1, ("advance_planned_m", p["advance_planned_m"])
assert abs(p["advance_error"]) <= tol, ("advance", p["advance_simulated_m"], p["advance_planned_m"])
assert p["stance_slip_max_m"] < slip, ("slip", p["stance_slip_max_m"], p["stance_slip_limb"])
c = p["cop"]
assert c["samples"] > 1000 and c["outside_steps"] == 0, ("cop", c)
assert j["setpoints_refused"] == 0, ("refused", j["setpoints_refused"])
print("physics: advance %.4f m against %.4f m planned (%+.2f %%), slip %.2f mm, tilt %.2f/%.2f deg, "
      "peak torque %.0f N m, CoP-ZMP error %.3f +- %.3f m, CoP margin %.1f mm, early touchdown %.1f mm, "
      "real-time factor %.2f"
      % (p["advance_simulated_m"], p["advance_planned_m"], 100 * p["advance_error"], 1e3 * p["stance_slip_max_m"],
         p["max_roll_deg"], p["max_pitch_deg"], p["peak_torque_nm"], c["error_mean_m"], c["error_std_m"],
         1e3 * c["min_support_margin_m"], 1e3 * p["early_touchdown_max_m"], j["real_time_factor"]))
PY
}

# lb_stop_robot: SIGTERM by PID, wait for its summary
lb_stop_robot() {
  kill -TERM "$ROBOT_PID"
  wait "$ROBOT_PID" || lb_fail "the fake robot exited $?"
  [ -s "$LOG/robot.json" ] || lb_fail "no fake-robot summary"
}

# lb_wait_line FILE REGEX SECONDS: wait until FILE has a line matching REGEX
lb_wait_line() {
  local i
  for ((i = 0; i < $3 * 10; i++)); do
    grep -Eq "$2" "$1" 2> /dev/null && return 0
    sleep 0.1
  done
  lb_fail "no line matching '$2' in $1 within $3 s"
}

# lb_check_robot MIN_SETPOINTS [SPEED_TOL]: zero violations; if SPEED_TOL, the
# measured speed within SPEED_TOL (relative) of the predicted one
lb_check_robot() {
  python3 - "$LOG/robot.json" "$1" "${2:-}" << 'PY' || lb_fail "fake-robot summary: $(cat "$LOG/robot.json")"
import json, sys
j = json.load(open(sys.argv[1]))
v = j["violations"]
assert all(x == 0 for x in v.values()), ("violations", v)
assert j["setpoints"] >= int(sys.argv[2]), ("setpoints", j["setpoints"])
if sys.argv[3]:
    m, p = j["measured_speed_mps"], j["predicted_speed_mps"]
    assert p and p > 0 and m and m > 0, (m, p)
    assert abs(m / p - 1) <= float(sys.argv[3]), ("speed", m, p, j.get("cycle_speeds_mps"))
    print("measured %.5f m/s, predicted %.5f m/s (%+.2f %%), %d cycles, %d setpoints, no violations"
          % (m, p, 100 * (m / p - 1), j["cycles_measured"], j["setpoints"]))
PY
}

# lb_check_status FILE GAIT AMAX VMAX PHASES: the DONE status in FILE (rsp-send
# --json lines) is of GAIT, carries the acceleration limit AMAX, a limit use
# in (0, 1], a peak joint speed within VMAX and PHASES positive phase times
lb_check_status() {
  python3 - "$@" << 'PY' || lb_fail "status of $1: $(grep DONE "$1" | tail -n 1)"
import json, sys
path, gait, amax, vmax, phases = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
done = [j for j in (json.loads(l) for l in open(path) if l.startswith("{")) if j["state"] == "DONE"]
assert done, "no DONE status"
j = done[-1]
assert j["gait"] == gait, ("gait", j["gait"])
assert abs(j["amax"] - amax) < 1e-9, ("amax", j["amax"])
assert 0 < j["limit_use"] <= 1, ("limit_use", j["limit_use"])
assert 0 < j["peak_joint_speed"] <= vmax * (1 + 1e-3), ("peak_joint_speed", j["peak_joint_speed"])
assert len(j["phase_times"]) == phases and all(t > 0 for t in j["phase_times"]), ("phase_times", j["phase_times"])
# the body's advance per cycle: the two-at-a-time's step; the crawl's at least its swing span, the
# speed times the cycle time (its duration is whole cycles; the two-at-a-time's adds its start and stop)
if gait == "crawl":
    stride = j["speed_mps"] * j["duration"] / j["cycles"]
    assert abs(j["stride"] - stride) < 1e-6 * stride and j["stride"] >= j["step_length"], ("stride", j, stride)
else:
    assert abs(j["stride"] - j["step_length"]) < 1e-9, ("stride", j["stride"], j["step_length"])
print("%s: amax %g rad/s^2, limit use %.3f, peak %.3f rad/s, phases %s, planning %.3f s"
      % (gait, j["amax"], j["limit_use"], j["peak_joint_speed"], " ".join("%.3f" % t for t in j["phase_times"]),
         j["planning_time"]))
PY
}
