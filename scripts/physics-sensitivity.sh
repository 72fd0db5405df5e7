#!/usr/bin/env bash
# The sensitivity table of docs/physics.md: every simulation parameter of
# rsp_physics.h at its default and at a lower and a higher value, on one
# crawl cycle (value iteration, 1 rad/s) and one two-at-a-time plan
# (1.62 rad/s, 4 cycles) replayed by rsp-sim-robot. Prints a Markdown table:
# advance error and stance slip per gait, the two-at-a-time gait's early
# touchdown and tilt, and falls.
# Usage: physics-sensitivity.sh BUILD TABLES
set -euo pipefail
BUILD=$1
TABLES=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$(dirname "$0")/physics-trajectories.sh" "$BUILD" "$TABLES" "$TMP"
# name low high (the default sits between)
cases=("default - -"
       "kp 20000 100000" "kd 200 900" "torque_limit 400 1600" "armature 0.3 3"
       "joint_damping 0 20" "friction_slide 0.4 1.2" "friction_torsion 0 0.02"
       "sole_thickness 0.01 0.04" "solref_timeconst 0.0025 0.02" "solref_dampratio 0.5 2"
       "timestep 0.0005 0.002")
echo "| parameter | value | crawl advance | crawl slip (mm) | two-at-a-time advance | two-at-a-time slip (mm) | early touchdown (mm) | max tilt (deg) | fell |"
echo "|---|---|---|---|---|---|---|---|---|"
for c in "${cases[@]}"; do
  read -r name lo hi <<< "$c"
  vals=("-")
  [ "$name" = default ] || vals=("$lo" "$hi")
  for v in "${vals[@]}"; do
    args=()
    [ "$name" = default ] || args=(--physics "$name=$v")
    for g in crawl two; do
      "$BUILD/tools/rsp-sim-robot" --replay "$TMP/$g.csv" --json "${args[@]}" > "$TMP/$g.json" 2> "$TMP/$g.err" \
        || echo '{"physics": null}' > "$TMP/$g.json"
    done
    python3 - "$TMP/crawl.json" "$TMP/two.json" "$name" "$v" << 'PY'
import json, sys
c, t = (json.load(open(p))["physics"] for p in sys.argv[1:3])
name, v = sys.argv[3], sys.argv[4]
if c is None or t is None:
    print("| %s | %s | diverged | | | | | | |" % (name, v)); sys.exit(0)
fell = ", ".join(g for g, p in (("crawl", c), ("two-at-a-time", t)) if p["fell"]) or "no"
print("| %s | %s | %+.2f %% | %.1f | %+.2f %% | %.1f | %.1f | %.2f | %s |"
      % (name, v, 100 * c["advance_error"], 1e3 * c["stance_slip_max_m"], 100 * t["advance_error"],
         1e3 * t["stance_slip_max_m"], 1e3 * t["early_touchdown_max_m"],
         max(t["max_roll_deg"], t["max_pitch_deg"], c["max_roll_deg"], c["max_pitch_deg"]), fell))
PY
  done
done
