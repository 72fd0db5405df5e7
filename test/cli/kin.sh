#!/usr/bin/env bash
# rsp-kin: fk reproduces docs/model.md's Chrono driving-pose vector (sec. 2),
# `ik` of `fk`'s output contains the original joints (same angle convention,
# every limb through the mirror rule, angles compared modulo 2 pi), and every
# bad-argument case exits 2 with a one-line message on stderr.
# Usage: kin.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
TOOL="$BUILD/tools/rsp-kin"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$TOOL" ] || fail "$TOOL not built"

# --- fk of the Chrono driving pose (15, 90, -30, -90, 90, -30, 90 deg) -------
read -r -a QC < <(python3 -c 'import math; print(" ".join(repr(math.radians(d)) for d in (15, 90, -30, -90, 90, -30, 90)))')
"$TOOL" fk --limb FR "${QC[@]}" > "$TMP/fk.json" || fail "fk of the Chrono pose failed"
python3 - "$TMP/fk.json" <<'PY' || fail "fk of the Chrono pose: wrong values"
import json, math, sys
j = json.load(open(sys.argv[1]))
want = (0.46276, -0.57098, -0.59065)
assert all(abs(a - b) < 1e-5 for a, b in zip(j["j7"], want)), j["j7"]
# x7 = (0, 0, -1): a vertical foot has pitch = roll = 0, and the sole lies
# d_f = 0.15 m straight below J7.
assert abs(j["pitch"]) < 1e-12 and abs(j["roll"]) < 1e-12, (j["pitch"], j["roll"])
assert all(abs(j["sole"][i] - j["j7"][i] - (0, 0, -0.15)[i]) < 1e-12 for i in range(3)), j["sole"]
for k in ("yaw", "foot_yaw"):
    assert -math.pi <= j[k] <= math.pi, (k, j[k])
assert set(j) == {"j7", "sole", "yaw", "pitch", "roll", "foot_yaw"}, sorted(j)
PY
[ "$(wc -l < "$TMP/fk.json")" -eq 1 ] || fail "fk output is not one line"

# --- round trip: ik(fk(q)) contains q, for every limb ------------------------
# FR joint vectors: nominal stance N1, the Chrono pose, two general poses
# with tilted feet and q7 != 0 (all well away from singularities).
FR_QS=(
  "0.0569 1.8833 0.0060 -1.9106 0.2068 0.0279 0"
  "${QC[*]}"
  "0.3 1.2 -0.4 -1.7 0.5 0.6 0.2"
  "-0.5 -1.0 0.8 1.4 -0.9 -1.1 -0.7"
)
n=0
for qfr in "${FR_QS[@]}"; do
  for limb in FR FL RR RL; do
    # Mirror rule (docs/model.md sec. 1): FL and RR negate the joints, RL keeps them.
    case $limb in FL|RR) s=-1 ;; *) s=1 ;; esac
    read -r -a Q < <(python3 -c 'import sys; s = float(sys.argv[1]); print(" ".join(repr(s * float(v)) for v in sys.argv[2:]))' "$s" $qfr)
    "$TOOL" fk --limb "$limb" "${Q[@]}" > "$TMP/fk.json" || fail "fk --limb $limb ${Q[*]} failed"
    read -r -a IKARGS < <(python3 - "$TMP/fk.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
x, y, z = j["j7"]
print(" ".join("%s %r" % kv for kv in (("--x", x), ("--y", y), ("--z", z), ("--yaw", j["yaw"]),
      ("--pitch", j["pitch"]), ("--roll", j["roll"]), ("--foot-yaw", j["foot_yaw"]))))
PY
)
    "$TOOL" ik --limb "$limb" "${IKARGS[@]}" > "$TMP/ik.json" || fail "ik --limb $limb ${IKARGS[*]} failed"
    python3 - "$TMP/ik.json" "${Q[@]}" <<'PY' || fail "$limb: ik of fk(${Q[*]}) lacks the original joints"
import json, math, sys
j = json.load(open(sys.argv[1]))
q = [float(v) for v in sys.argv[2:]]
sols = j["solutions"]
assert isinstance(sols, list) and sols, "no solutions"
for s in sols:
    assert set(s) == {"family", "q", "within_limits", "collision_free"}, sorted(s)
    assert isinstance(s["family"], int) and 1 <= s["family"] <= 8, s["family"]
    assert len(s["q"]) == 7 and isinstance(s["within_limits"], bool) and isinstance(s["collision_free"], bool)
def dist(a, b):
    return max(abs(math.remainder(x - y, 2 * math.pi)) for x, y in zip(a, b))
best = min(dist(s["q"], q) for s in sols)
if best > 1e-7:
    print("closest solution is %.3g rad away; solutions: %s" % (best, [s["q"] for s in sols]))
    sys.exit(1)
PY
    n=$((n + 1))
  done
done
[ "$n" -eq 16 ] || fail "ran $n round trips, want 16"

# Without --foot-yaw, q7 = 0 (foot_yaw = yaw).
"$TOOL" ik --limb FR --x 0.6 --y -0.5 --z -0.6 --yaw -1.5707963267948966 > "$TMP/ik.json" || fail "ik of N1 failed"
python3 - "$TMP/ik.json" <<'PY' || fail "ik without --foot-yaw"
import json, sys
sols = json.load(open(sys.argv[1]))["solutions"]
assert sols and all(s["q"][6] == 0 for s in sols), sols
PY

# --- help and usage errors ---------------------------------------------------
"$TOOL" --help | grep -q "usage: rsp-kin fk" || fail "--help"
"$TOOL" fk --help | grep -q "usage" || fail "fk --help"
"$TOOL" ik --help | grep -q "usage" || fail "ik --help"

expect_usage() { # description, then the arguments
  local what=$1; shift
  local rc=0
  "$TOOL" "$@" > "$TMP/out.txt" 2> "$TMP/err.txt" || rc=$?
  [ "$rc" -eq 2 ] || fail "$what: exit $rc, want 2 (args: $*)"
  [ "$(wc -l < "$TMP/err.txt")" -eq 1 ] || fail "$what: want one line on stderr, got: $(cat "$TMP/err.txt")"
  grep -q '^rsp-kin: ' "$TMP/err.txt" || fail "$what: message lacks the 'rsp-kin: ' prefix: $(cat "$TMP/err.txt")"
  [ ! -s "$TMP/out.txt" ] || fail "$what: printed to stdout"
  if [ -n "${WANT:-}" ]; then
    grep -qF -- "$WANT" "$TMP/err.txt" || fail "$what: message '$(cat "$TMP/err.txt")' lacks '$WANT'"
  fi
}
J7="0.1 0.2 0.3 0.4 0.5 0.6 0.7"
IK="--limb FR --x 0.6 --y -0.5 --z -0.6 --yaw -1.57"
WANT="missing command" expect_usage "no arguments"
WANT="unknown command 'kf'" expect_usage "unknown command" kf --limb FR $J7
WANT="unknown option '--bogus'" expect_usage "fk unknown flag" fk --bogus FR $J7
WANT="unknown option '--bogus'" expect_usage "ik unknown flag" ik $IK --bogus 1
WANT="--limb expects a value" expect_usage "fk missing --limb value" fk --limb
WANT="--x expects a value" expect_usage "ik missing value" ik --limb FR --y -0.5 --z -0.6 --yaw 0 --x
WANT="missing --limb" expect_usage "fk missing --limb" fk $J7
WANT="missing --limb" expect_usage "ik missing --limb" ik --x 0.6 --y -0.5 --z -0.6 --yaw 0
WANT="missing --yaw" expect_usage "ik missing --yaw" ik --limb FR --x 0.6 --y -0.5 --z -0.6
WANT="missing --z" expect_usage "ik missing --z" ik --limb FR --x 0.6 --y -0.5 --yaw 0
WANT="--x expects a number, got 'abc'" expect_usage "ik bad number" ik --limb FR --x abc --y -0.5 --z -0.6 --yaw 0
WANT="--pitch expects a number, got '0.1x'" expect_usage "ik trailing junk" ik $IK --pitch 0.1x
WANT="--roll expects a number, got ''" expect_usage "ik empty number" ik $IK --roll ""
WANT="Q3 expects a number, got 'abc'" expect_usage "fk bad joint" fk --limb FR 0.1 0.2 abc 0.4 0.5 0.6 0.7
WANT="--limb expects FR, FL, RR or RL, got 'XX'" expect_usage "fk bad limb" fk --limb XX $J7
WANT="--limb expects FR, FL, RR or RL, got 'fr2'" expect_usage "ik bad limb" ik --limb fr2 --x 0.6 --y -0.5 --z -0.6 --yaw 0
WANT="expects 7 joint angles Q1..Q7, got 6" expect_usage "fk 6 joints" fk --limb FR 0.1 0.2 0.3 0.4 0.5 0.6
WANT="expects 7 joint angles Q1..Q7, got 8" expect_usage "fk 8 joints" fk --limb FR $J7 0.8
WANT="expects 7 joint angles Q1..Q7, got 0" expect_usage "fk no joints" fk --limb FR
WANT="--x expects a finite number, got 'inf'" expect_usage "ik inf" ik --limb FR --x inf --y -0.5 --z -0.6 --yaw 0
WANT="--yaw expects a finite number, got 'nan'" expect_usage "ik nan" ik --limb FR --x 0.6 --y -0.5 --z -0.6 --yaw nan
WANT="--foot-yaw expects a finite number, got '1e999'" expect_usage "ik overflow" ik $IK --foot-yaw 1e999
WANT="Q7 expects a finite number, got 'nan'" expect_usage "fk nan joint" fk --limb FR 0.1 0.2 0.3 0.4 0.5 0.6 nan
WANT="Q1 expects a finite number, got '-inf'" expect_usage "fk -inf joint" fk --limb FR -inf 0.2 0.3 0.4 0.5 0.6 0.7
WANT="--x given twice" expect_usage "ik duplicate flag" ik $IK --x 0.5
WANT="unexpected argument '0.3'" expect_usage "ik positional" ik $IK 0.3
echo "kin.sh: ok ($n round trips)"
