#!/usr/bin/env bash
# Build the default IK table set (families 1..8, default grid of
# rsp_ik_table.h) into OUT_DIR as ik_family1.rspt .. ik_family8.rspt, two
# families at a time (one thread each; 2 cores), verify each, and print one
# summary line per file. Usage: scripts/make-tables.sh BUILD_DIR OUT_DIR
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
printf 'total %.1f s\n' "$(awk -v a="$t_all" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')"
exit $status
