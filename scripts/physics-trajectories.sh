#!/usr/bin/env bash
# The two trajectories the physics benchmark and the sensitivity table replay:
# one crawl cycle (value iteration, 1 rad/s) as OUT/crawl.csv and one
# two-at-a-time plan (1.62 rad/s, 4 cycles) as OUT/two.csv, both every 5 ms.
# Usage: physics-trajectories.sh BUILD TABLES OUT
set -euo pipefail
"$1/tools/rsp-crawl" --tables "$2" --vmax 1 --method vi --cycles 1 --dt 0.005 \
  --trajectory-out "$3/crawl.csv" --json > /dev/null
"$1/tools/rsp-zmp" --tables "$2" --vmax 1.62 --dt 0.005 --trajectory-out "$3/two.csv" --json > /dev/null
