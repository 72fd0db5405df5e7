#!/usr/bin/env bash
# The physics part of `make bench`: how fast rsp-sim-robot's MuJoCo model runs
# (real-time factor = simulated seconds per wall-clock second; the LCM mode
# needs >= 1 to follow the daemon at 1 kHz) on one crawl cycle (value
# iteration, 1 rad/s) and one two-at-a-time plan (1.62 rad/s) replayed without
# LCM, with the physics verdict of each.
# Usage: bench-physics.sh BUILD TABLES
set -euo pipefail
BUILD=$1
TABLES=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$(dirname "$0")/physics-trajectories.sh" "$BUILD" "$TABLES" "$TMP"
for g in crawl two; do
  "$BUILD/tools/rsp-sim-robot" --replay "$TMP/$g.csv" --json > "$TMP/$g.json"
  python3 - "$TMP/$g.json" "$g" << 'PY'
import json, sys
j = json.load(open(sys.argv[1]))
p = j["physics"]
name = {"crawl": "crawl, 1 cycle at 1 rad/s", "two": "two-at-a-time, 4 cycles at 1.62 rad/s"}[sys.argv[2]]
print("  %-38s real-time factor %5.1f (%d steps, %.1f s simulated); advance %+.2f %%, slip %.1f mm, %s"
      % (name, j["real_time_factor"], p["steps"], p["sim_time_s"], 100 * p["advance_error"],
         1e3 * p["stance_slip_max_m"], "FELL" if p["fell"] else "stood"))
PY
done
