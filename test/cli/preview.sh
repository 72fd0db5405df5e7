#!/usr/bin/env bash
# rsp-preview: the gains file (Gi, Gx 1..3, Gp 1..N with Gp(1) = -Gi), the
# tracking of a step sequence from a reference file (from rest, last value
# held, ZMP error below 1e-5 m once settled), and bad parameters or files
# exiting 2 with a message.
# Usage: preview.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
TOOL="$BUILD/tools/rsp-preview"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$TOOL" ] || fail "$TOOL not built"
ARGS=(--zc 0.5475 --dt 0.005 --qe 1 --r 1e-6 --horizon 1.6)
"$TOOL" "${ARGS[@]}" --gains-out "$TMP/gains.csv" > "$TMP/out.txt" || fail "gains run failed"
grep -q "N 320" "$TMP/out.txt" || fail "summary does not say N 320"
python3 - "$TMP" <<'PY' > "$TMP/ref.csv" || fail "cannot make the reference"
print("t,zmp_ref")
for k in range(int(14 / 0.005)):
    t = k * 0.005
    print(f"{t:.3f},{0.05 if t < 2 else 0.15 if t < 6 else 0.4 if t < 10 else 0.25}")
PY
"$TOOL" "${ARGS[@]}" --zmp-ref "$TMP/ref.csv" --out "$TMP/track.csv" > /dev/null || fail "tracking run failed"
python3 - "$TMP" <<'PY' || fail "gains or tracking wrong"
import csv, sys
d = sys.argv[1]
g = list(csv.DictReader(open(f"{d}/gains.csv")))
names = [r["name"] for r in g]
assert names[0] == "Gi" and names[1:4] == ["Gx"] * 3 and names[4:] == ["Gp"] * 320, names[:6]
assert [int(r["index"]) for r in g[4:]] == list(range(1, 321))
gi = float(g[0]["value"]); gp1 = float(g[4]["value"])
assert gi > 0 and gp1 == -gi, (gi, gp1)
rows = list(csv.DictReader(open(f"{d}/track.csv")))
assert list(rows[0]) == ["t", "zmp_ref", "x", "xd", "xdd", "zmp"], list(rows[0])
assert len(rows) == 2800
r0 = rows[0]
assert float(r0["x"]) == 0.05 and float(r0["xd"]) == 0 and float(r0["xdd"]) == 0 and abs(float(r0["zmp"]) - 0.05) < 1e-15
worst = 0.0
for r in rows:
    t = float(r["t"])
    if (4.0 < t < 4.3) or (8.0 < t < 8.3) or t > 12.0:
        worst = max(worst, abs(float(r["zmp"]) - float(r["zmp_ref"])))
assert worst < 1e-5, worst
PY
expect2() {
  set +e; "$TOOL" "$@" > /dev/null 2> "$TMP/err"; local c=$?; set -e
  [ "$c" = 2 ] || fail "rsp-preview $* exited $c, expected 2"
  [ -s "$TMP/err" ] || fail "rsp-preview $* printed no message"
}
expect2 --zc 0.5 --dt 0.005 --qe 1 --r 1e-6
expect2 "${ARGS[@]/0.005/0}"
expect2 --zc nan --dt 0.005 --qe 1 --r 1e-6 --horizon 1.6
expect2 "${ARGS[@]}" --zmp-ref "$TMP/ref.csv"
printf 'time,zmp\n0,0\n' > "$TMP/bad1.csv"; expect2 "${ARGS[@]}" --zmp-ref "$TMP/bad1.csv" --out "$TMP/o.csv"
printf 't,zmp_ref\n0,0\n0.005,0\n0.02,0\n' > "$TMP/bad2.csv"; expect2 "${ARGS[@]}" --zmp-ref "$TMP/bad2.csv" --out "$TMP/o.csv"
grep -q "uniform" "$TMP/err" || fail "non-uniform steps not named"
printf 't,zmp_ref\n0,nan\n' > "$TMP/bad3.csv"; expect2 "${ARGS[@]}" --zmp-ref "$TMP/bad3.csv" --out "$TMP/o.csv"
printf 't,zmp_ref\n' > "$TMP/bad4.csv"; expect2 "${ARGS[@]}" --zmp-ref "$TMP/bad4.csv" --out "$TMP/o.csv"
expect2 "${ARGS[@]}" --zmp-ref "$TMP/missing.csv" --out "$TMP/o.csv"
echo "preview.sh: OK"
