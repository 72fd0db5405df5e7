#!/usr/bin/env bash
# `make demo` (foundation stage): report the robot model and the IK tables.
# The daemon + fake-robot loopback joins this demo with the daemon issue.
set -euo pipefail
build=${1:-build}
tables=${2:-tables/default}
echo "== robot model"
"$build/tools/rsp-model" info
echo
echo "== IK of the nominal stance (FR J7 = (0.60, -0.50, -0.60), yaw -90 deg)"
"$build/tools/rsp-kin" ik --limb FR --x 0.60 --y -0.50 --z -0.60 --yaw -1.5707963267948966
echo
echo "== IK lookup tables in $tables"
shopt -s nullglob
files=("$tables"/*.rspt)
if [[ ${#files[@]} -eq 0 ]]; then
  echo "no tables found (run: make tables)" >&2
  exit 1
fi
for f in "${files[@]}"; do
  "$build/tools/rsp-precompute" verify "$f" | sed 's/^/  /'
done
