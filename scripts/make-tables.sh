#!/usr/bin/env bash
# Build the default table set into OUT_DIR, two jobs at a time (one thread
# each; 2 cores), verify each, and print one summary line per file:
#  - IK tables of families 1..8 (default grid of rsp_ik_table.h):
#    ik_family1.rspt .. ik_family8.rspt;
#  - crawl value-iteration tables of the default family 3 (the paper's 8th)
#    at step heights 6 and 10 cm, v_max 1 rad/s (rsp_vi_table.h):
#    vi_family3_h060.{value,policy}.rspt, vi_family3_h100.{value,policy}.rspt;
#  - the two-at-a-time gait's shape table on the family-6 IK table at step
#    height 6 cm (rsp_zmp_shape_table.h): zmp_shapes_family6_h060.rspt.
# Usage: scripts/make-tables.sh BUILD_DIR OUT_DIR
set -euo pipefail
if [ $# -ne 2 ]; then
    echo "usage: $0 BUILD_DIR OUT_DIR" >&2
    exit 2
fi
TOOL="$1/tools/rsp-precompute"
OUT=$2
[ -x "$TOOL" ] || { echo "$0: $TOOL not found (build first)" >&2; exit 1; }
mkdir -p "$OUT"
LOG=$(mktemp -d)
trap 'rm -rf "$LOG"' EXIT
t_all=$(date +%s.%N)
build_one() {
    local f=$1 t0 t1
    t0=$(date +%s.%N)
    "$TOOL" ik --family "$f" --out "$OUT/ik_family$f.rspt" --threads 1 --quiet \
        2>"$LOG/err$f" || { echo "family $f failed: $(cat "$LOG/err$f")" >&2; return 1; }
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }' >"$LOG/time$f"
}
status=0
for pair in "1 2" "3 4" "5 6" "7 8"; do
    pids=()
    for f in $pair; do
        build_one "$f" &
        pids+=($!)
    done
    for p in "${pids[@]}"; do
        wait "$p" || status=1
    done
done
[ $status = 0 ] || { echo "$0: some builds failed" >&2; exit 1; }
build_vi() {
    local h=$1 mm t0 t1
    mm=$(awk -v h="$h" 'BEGIN { printf "%03d", h * 1000 + 0.5 }')
    t0=$(date +%s.%N)
    "$TOOL" vi --family 3 --step-height "$h" --vmax 1 --threads 1 --quiet \
        --out "$OUT/vi_family3_h$mm" 2>"$LOG/errvi$mm" \
        || { echo "vi H $h failed: $(cat "$LOG/errvi$mm")" >&2; return 1; }
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }' >"$LOG/timevi$mm"
}
pids=()
for h in 0.06 0.10; do
    build_vi "$h" &
    pids+=($!)
done
for p in "${pids[@]}"; do
    wait "$p" || status=1
done
[ $status = 0 ] || { echo "$0: some VI builds failed" >&2; exit 1; }
t0=$(date +%s.%N)
"$TOOL" zmp-shapes --ik "$OUT/ik_family6.rspt" --step-height 0.06 --out "$OUT/zmp_shapes_family6_h060.rspt" \
    --quiet 2>"$LOG/errshapes" || { echo "$0: zmp-shapes failed: $(cat "$LOG/errshapes")" >&2; exit 1; }
t_shapes=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
for mm in 060 100; do
    file="$OUT/vi_family3_h$mm.policy.rspt"
    if ! "$TOOL" verify "$file" >"$LOG/verifyvi$mm" 2>&1; then
        echo "$0: verify failed for $file:" >&2
        cat "$LOG/verifyvi$mm" >&2
        status=1
        continue
    fi
    printf '%s (+ .value.rspt)  %s feasible lengths  build %.1f s  verify OK\n' "$file" \
        "$(grep -c 'start x' "$LOG/verifyvi$mm")" "$(cat "$LOG/timevi$mm")"
done
for f in 1 2 3 4 5 6 7 8; do
    file="$OUT/ik_family$f.rspt"
    if ! "$TOOL" verify "$file" >"$LOG/verify$f" 2>&1; then
        echo "$0: verify failed for $file:" >&2
        cat "$LOG/verify$f" >&2
        status=1
        continue
    fi
    size=$(stat -c %s "$file")
    frac=$(sed -n 's/^  valid_frac=\([0-9.]*\)$/\1/p' "$LOG/verify$f")
    printf '%s  size %d bytes  valid_frac %s  build %.1f s  verify OK\n' \
        "$file" "$size" "$frac" "$(cat "$LOG/time$f")"
done
file="$OUT/zmp_shapes_family6_h060.rspt"
if "$TOOL" verify "$file" >"$LOG/verifyshapes" 2>&1; then
    printf '%s  build %.1f s  verify OK\n' "$file" "$t_shapes"
else
    echo "$0: verify failed for $file:" >&2
    cat "$LOG/verifyshapes" >&2
    status=1
fi
printf 'total %.1f s\n' "$(awk -v a="$t_all" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')"
exit $status
