#!/usr/bin/env bash
# rsp-figures zmp --quick (Fig. 7) on a reduced family-6 IK table (same
# lookups as the default one where the gait goes, test/support/gait_table.h):
# CSV header and rows, the sqrt rule's minimum need near the paper's 1.1 rad/s
# at about 0.1 m, the optimal rule's smallest feasible limit per step length
# (one value per L on every rule's row, below the sqrt rule's minimum need:
# re-timed, the gait slows down instead of becoming infeasible), a real PNG
# with the optimal curve, the printed lines consistent with the CSV; bad
# arguments exit 2, a missing table 1. (Fig. 12: figures_compare.sh.)
# Usage: figures_zmp.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
source "$2/test/support/check_png.sh"
TOOL="$BUILD/tools/rsp-figures"
PRE="$BUILD/tools/rsp-precompute"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$TOOL" ] && [ -x "$PRE" ] || fail "tools not built"

mkdir "$TMP/tab"
"$PRE" ik --family 6 --out "$TMP/tab/ik_family6.rspt" --x 0.28:0.84:0.04 --y -0.62:-0.34:0.035 \
    --z -0.725:-0.5:0.025 --quiet || fail "rsp-precompute ik failed"
"$TOOL" zmp --quick --out "$TMP/z" --tables "$TMP/tab" > "$TMP/z.txt" 2> "$TMP/z.err" \
    || { cat "$TMP/z.err" >&2; fail "rsp-figures zmp failed"; }
for f in z/fig7_need_vs_step.csv z/fig7_need_vs_step.png z/fig7_need_vs_step.gp; do
  [ -s "$TMP/$f" ] || fail "$f missing"
done
check_png "$TMP/z/fig7_need_vs_step.png" 20000 || fail "no proper PNG"
grep -q "using .*:14 with linespoints.*optimal timing" "$TMP/z/fig7_need_vs_step.gp" || fail "no optimal curve in the plot"
grep -q "^sqrt .*T_s = 3.698 sqrt(L)" "$TMP/z.txt" || fail "zmp did not describe the sqrt rule"
grep -q "^optimal .*re-timed at the limit" "$TMP/z.txt" || fail "zmp did not describe the optimal rule"

python3 - "$TMP" <<'PY' || fail "figure data wrong"
import csv, math, re, sys
d = sys.argv[1]
H7 = ("rule,step_length_m,feasible,need_rad_s,need_whole_rad_s,speed_mps,speed_ftmin,t_swing_s,t_transfer_s,"
      "t_lift_s,zmp_bias_x_m,zmp_std_x_m,min_zmp_margin_m,optimal_min_limit_rad_s,optimal_speed_mps,reason")
assert open(f"{d}/z/fig7_need_vs_step.csv").readline().strip() == H7
F = 60 / 0.3048

# Fig. 7: 3 rules x 9 lengths (0.02..0.34, step 0.04)
rows = list(csv.DictReader(open(f"{d}/z/fig7_need_vs_step.csv")))
assert len(rows) == 27, len(rows)
grid = [round(0.02 + 0.04 * i, 3) for i in range(9)]
for rule in ("fixed", "foot-speed", "sqrt"):
    rr = [r for r in rows if r["rule"] == rule]
    assert [float(r["step_length_m"]) for r in rr] == grid, rule
    assert any(r["feasible"] == "1" for r in rr), rule
for r in rows:
    L, v = float(r["step_length_m"]), float(r["speed_mps"])
    assert abs(v - L / (2 * (float(r["t_swing_s"]) + float(r["t_transfer_s"])))) < 1e-7, r
    assert abs(float(r["speed_ftmin"]) - v * F) < 1e-5
    if r["feasible"] == "1":
        assert float(r["need_rad_s"]) > 0 and float(r["need_whole_rad_s"]) >= float(r["need_rad_s"]) - 1e-9
        assert float(r["min_zmp_margin_m"]) >= 0 and r["reason"] == ""
    else:
        assert r["need_rad_s"] == "" and r["reason"] != "", r
sq = [r for r in rows if r["rule"] == "sqrt" and r["feasible"] == "1"]
best = min(sq, key=lambda r: float(r["need_rad_s"]))
need_min, L_min = float(best["need_rad_s"]), float(best["step_length_m"])
assert 1.0 <= need_min <= 1.25, need_min
assert 0.06 <= L_min <= 0.18, L_min
out = open(f"{d}/z.txt").read()
m = re.search(r"^sqrt .*\n\s+minimum need ([0-9.]+) rad/s at L ([0-9.]+) m", out, re.M)
assert m and abs(float(m.group(1)) - need_min) < 1e-3 and abs(float(m.group(2)) - L_min) < 1e-9, out


# The optimal rule: one smallest feasible limit per L in [0.2, 5] (to 0.02
# rad/s), repeated on each rule's row, with the steady cycle's speed there.
opt = {}
for r in rows:
    key = r["step_length_m"]
    val = (r["optimal_min_limit_rad_s"], r["optimal_speed_mps"])
    assert opt.setdefault(key, val) == val, (key, val, opt[key])
feas = {float(L): (float(v), float(s)) for L, (v, s) in opt.items() if v != ""}
assert len(feas) >= 6, opt
for L, (v, s) in feas.items():
    assert 0.2 - 1e-9 <= v <= 5.0 + 1e-9, (L, v)
    assert 0 < s < 1.0, (L, s)
for L, (v, s) in opt.items():
    assert (v == "") == (s == ""), (L, v, s)
# Re-timed, the gait is feasible below the sqrt rule's minimum need at its
# step length and at most lengths where the sqrt rule is feasible.
assert float(L_min) in feas and feas[float(L_min)][0] < need_min, (L_min, feas)
both = [float(r["step_length_m"]) for r in sq if float(r["step_length_m"]) in feas]
assert len(both) >= len(sq) - 1, (both, len(sq))
for L in both:
    n = [float(r["need_rad_s"]) for r in sq if float(r["step_length_m"]) == L][0]
    assert feas[L][0] <= n + 1e-9, (L, feas[L], n)
vmin = min(v for v, s in feas.values())
Lopt = min(L for L, (v, s) in feas.items() if v == vmin)
m = re.search(r"^optimal .*\n\s+minimum limit (?:<= )?([0-9.]+) rad/s at L ([0-9.]+) m; there [0-9.]+ ft/min "
              r"\(([0-9.]+) m/s\); feasible at ([0-9]+) of 9 lengths", out, re.M)
assert m, out
assert abs(float(m.group(1)) - vmin) < 1e-3 and abs(float(m.group(2)) - Lopt) < 1e-9, (m.groups(), vmin, Lopt)
assert abs(float(m.group(3)) - feas[Lopt][1]) < 1e-4 and int(m.group(4)) == len(feas), m.groups()
PY

set +e
"$TOOL" zmp > /dev/null 2> "$TMP/e1"; c1=$?
"$TOOL" zmp --out "$TMP/x" --bogus > /dev/null 2> "$TMP/e2"; c2=$?
"$TOOL" zmp --out > /dev/null 2> "$TMP/e3"; c3=$?
"$TOOL" zmp --out "$TMP/x" --quick extra > /dev/null 2> "$TMP/e4"; c4=$?
"$TOOL" zmp --quick --out "$TMP/x" --tables "$TMP/nothing-here" > /dev/null 2> "$TMP/e8"; c8=$?
set -e
for k in 1 2 3 4; do
  eval "c=\$c$k"
  [ "$c" = 2 ] || fail "bad arguments case $k exited $c, expected 2"
  [ -s "$TMP/e$k" ] || fail "bad arguments case $k printed no message"
done
[ "$c8" = 1 ] || fail "a missing IK table exited $c8, expected 1"
grep -q "rsp-precompute ik --family 6" "$TMP/e8" || fail "missing-table message does not say how to build it"
echo "figures_zmp.sh: OK"
