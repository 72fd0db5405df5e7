#!/usr/bin/env bash
# rsp-precompute CLI: tiny ik build, verify OK, corrupted copy => exit 1 with
# "checksum", bad flags => exit 2. Usage: precompute.sh BUILD_DIR SOURCE_DIR
set -u
BUILD=$1
TOOL="$BUILD/tools/rsp-precompute"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
expect() { # expect CODE DESCRIPTION -- command...
    local want=$1 what=$2; shift 3
    "$@" >"$TMP/out" 2>"$TMP/err"; local got=$?
    if [ "$got" != "$want" ]; then
        echo "FAIL: $what: exit $got, expected $want"; cat "$TMP/err"; fail=1
    fi
}
GRID=(--x 0.52:0.68:0.04 --y -0.57:-0.43:0.035 --z -0.65:-0.55:0.025 --yaw -pi:pi:0.2617993877991494)
expect 0 "ik build" -- "$TOOL" ik --family 6 --out "$TMP/t.rspt" "${GRID[@]}"
expect 0 "verify good table" -- "$TOOL" verify "$TMP/t.rspt"
grep -q "^OK" "$TMP/out" || { echo "FAIL: verify prints no OK line"; fail=1; }
grep -q "family 6" "$TMP/out" || { echo "FAIL: verify does not show the family"; fail=1; }
# Same inputs, same bytes.
expect 0 "ik rebuild" -- "$TOOL" ik --family 6 --out "$TMP/t2.rspt" "${GRID[@]}" --threads 1
cmp -s "$TMP/t.rspt" "$TMP/t2.rspt" || { echo "FAIL: rebuild is not byte-identical"; fail=1; }
# Flip one payload byte.
cp "$TMP/t.rspt" "$TMP/bad.rspt"
python3 - "$TMP/bad.rspt" <<'PY'
import sys
p = sys.argv[1]
b = bytearray(open(p, 'rb').read())
b[2048 + 100] ^= 0x40
open(p, 'wb').write(b)
PY
expect 1 "verify corrupted table" -- "$TOOL" verify "$TMP/bad.rspt"
grep -qi "checksum" "$TMP/err" || { echo "FAIL: corrupted-table message lacks 'checksum'"; cat "$TMP/err"; fail=1; }
expect 1 "verify missing file" -- "$TOOL" verify "$TMP/missing.rspt"
# Usage errors.
expect 2 "no subcommand" -- "$TOOL"
expect 2 "unknown subcommand" -- "$TOOL" frobnicate
expect 2 "verify without file" -- "$TOOL" verify
expect 2 "family 0" -- "$TOOL" ik --family 0 --out "$TMP/x.rspt"
expect 2 "family 9" -- "$TOOL" ik --family 9 --out "$TMP/x.rspt"
expect 2 "family not a number" -- "$TOOL" ik --family abc --out "$TMP/x.rspt"
expect 2 "missing --out" -- "$TOOL" ik --family 3
expect 2 "MIN >= MAX" -- "$TOOL" ik --family 3 --out "$TMP/x.rspt" --x 1.0:0.2:0.04
expect 2 "STEP <= 0" -- "$TOOL" ik --family 3 --out "$TMP/x.rspt" --x 0.2:1.0:0
expect 2 "not a whole number of steps" -- "$TOOL" ik --family 3 --out "$TMP/x.rspt" --x 0.2:1.0:0.3
expect 2 "malformed range" -- "$TOOL" ik --family 3 --out "$TMP/x.rspt" --y -0.9:-0.2
expect 2 "pitch grid without 0" -- "$TOOL" ik --family 3 --out "$TMP/x.rspt" --pitch 0.1:0.3:0.1
expect 2 "threads 0" -- "$TOOL" ik --family 3 --out "$TMP/x.rspt" --threads 0
expect 2 "unknown flag" -- "$TOOL" ik --family 3 --out "$TMP/x.rspt" --bogus
expect 2 "too many points" -- "$TOOL" ik --family 3 --out "$TMP/x.rspt" --x 0:1:0.0001 --y 0:1:0.001
expect 2 "workspace: step out of range" -- "$TOOL" workspace --step -1
expect 2 "workspace: unknown flag" -- "$TOOL" workspace --bogus
expect 2 "workspace: yaw step not a number" -- "$TOOL" workspace --yaw-step abc
# A coarse study runs and names the paper's families in JSON.
"$TOOL" workspace --step 0.1 --yaw-step 30 --json > "$TMP/ws.json" 2> "$TMP/err" || { echo "FAIL: coarse workspace study"; cat "$TMP/err"; fail=1; }
python3 - "$TMP/ws.json" <<'PY' || fail=1
import json, sys
d = json.load(open(sys.argv[1]))
fams = {d["paper_3rd_family"], d["paper_8th_family"]}
assert len(fams) == 2 and fams <= set(range(1, 9)), d
assert len(d["families"]) == 8
PY
[ ! -e "$TMP/x.rspt" ] || { echo "FAIL: a usage error wrote a file"; fail=1; }
[ $fail = 0 ] && echo "precompute.sh: all passed"
exit $fail
