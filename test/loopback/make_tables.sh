#!/usr/bin/env bash
# Fixture of the loopback tests: a small table directory for rspd in
# BUILD/test-tables/loopback: the gait's family-6 IK table on the reduced grid
# of test/support/gait_table.c (same lookups and yaw law as the default
# table), a crawl VI pair of family 3 at 6 cm on the small mesh of
# test/cli/crawl.sh, and a two-at-a-time shape table on that IK table at
# 1.5 and 1.75 rad/s, 20 rad/s^2. About 8 s; kept between runs (tables are
# deterministic).
# Usage: make_tables.sh BUILD_DIR
set -euo pipefail
BUILD=$1
OUT="$BUILD/test-tables/loopback"
PRE="$BUILD/tools/rsp-precompute"
mkdir -p "$OUT"
if [ -f "$OUT/ik_family6.rspt" ] && [ -f "$OUT/vi_family3_h060.policy.rspt" ] \
   && [ -f "$OUT/zmp_shapes_family6_h060.rspt" ] \
   && "$PRE" verify "$OUT/zmp_shapes_family6_h060.rspt" > /dev/null 2>&1 \
   && "$PRE" verify "$OUT/ik_family6.rspt" > /dev/null 2>&1 \
   && "$PRE" verify "$OUT/vi_family3_h060.policy.rspt" > /dev/null 2>&1; then
  echo "loopback tables present in $OUT"
  exit 0
fi
"$PRE" ik --family 6 --out "$OUT/ik_family6.rspt" --x 0.28:0.84:0.04 --y -0.62:-0.34:0.035 \
    --z -0.725:-0.50:0.025 --threads 2 --quiet
"$PRE" vi --family 3 --step-height 0.06 --vmax 1 --out "$OUT/vi_family3_h060" --x 0:0.8:0.04 \
    --y -0.49:-0.41:0.04 --z-levels 2 --lengths 0.56:0.64:0.04 --candidates 8 --quiet
"$PRE" zmp-shapes --ik "$OUT/ik_family6.rspt" --out "$OUT/zmp_shapes_family6_h060.rspt" --vmax 1.5:1.75:0.25 \
    --amax 20 --quiet
echo "loopback tables built in $OUT"
