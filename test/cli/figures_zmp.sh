#!/usr/bin/env bash
# rsp-figures zmp --quick (Fig. 7) and compare --quick with a given crawl
# slope (Fig. 12) on a reduced family-6 IK table (same lookups as the
# default one where the gait goes, test/support/gait_table.h): CSV headers and
# rows, the sqrt rule's minimum need near the paper's 1.1 rad/s at about
# 0.1 m, real PNGs, the two-at-a-time speed 0 below its threshold and equal to
# the fastest feasible step length's elsewhere, the crawl exactly linear, the
# printed verdict consistent with the CSV; bad arguments exit 2, a missing
# table 1.
# Usage: figures_zmp.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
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
"$TOOL" compare --quick --crawl-ftmin-per-rad-s 15.69 --out "$TMP/c" --tables "$TMP/tab" > "$TMP/c.txt" \
    2> "$TMP/c.err" || { cat "$TMP/c.err" >&2; fail "rsp-figures compare failed"; }
for f in z/fig7_need_vs_step.csv z/fig7_need_vs_step.png c/fig12_speed_vs_limit.csv c/fig12_speed_vs_limit.png; do
  [ -s "$TMP/$f" ] || fail "$f missing"
done
for f in z/fig7_need_vs_step.png c/fig12_speed_vs_limit.png; do
  head -c 8 "$TMP/$f" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" || fail "$f is not a PNG"
  [ "$(stat -c %s "$TMP/$f")" -gt 20000 ] || fail "$f is suspiciously small"
done
grep -q "^sqrt .*T_s = 3.698 sqrt(L)" "$TMP/z.txt" || fail "zmp did not describe the sqrt rule"
grep -q "given: --crawl-ftmin-per-rad-s 15.69" "$TMP/c.txt" || fail "compare did not say the crawl slope was given"

python3 - "$TMP" <<'PY' || fail "figure data wrong"
import csv, math, re, sys
d = sys.argv[1]
H7 = ("rule,step_length_m,feasible,need_rad_s,need_whole_rad_s,speed_mps,speed_ftmin,t_swing_s,t_transfer_s,"
      "t_lift_s,zmp_bias_x_m,zmp_std_x_m,min_zmp_margin_m,reason")
H12 = ("v_limit_rad_s,zmp_speed_mps,zmp_speed_ftmin,zmp_step_length_m,crawl_speed_mps,crawl_speed_ftmin,"
       "zmp_retimed_speed_mps,zmp_retimed_speed_ftmin,zmp_retimed_step_length_m,zmp_retimed_c")
assert open(f"{d}/z/fig7_need_vs_step.csv").readline().strip() == H7
assert open(f"{d}/c/fig12_speed_vs_limit.csv").readline().strip() == H12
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

# Fig. 12: V 0.50..8.00 step 0.01
rows = list(csv.DictReader(open(f"{d}/c/fig12_speed_vs_limit.csv")))
assert len(rows) == 751, len(rows)
faster = False
for i, r in enumerate(rows):
    V = float(r["v_limit_rad_s"])
    assert abs(V - (0.5 + 0.01 * i)) < 1e-9, V
    c = float(r["crawl_speed_mps"])
    assert abs(c - 15.69 * V * 0.3048 / 60) < 1e-9, (V, c)
    assert abs(float(r["crawl_speed_ftmin"]) - 15.69 * V) < 1e-6
    z = float(r["zmp_speed_mps"])
    assert abs(float(r["zmp_speed_ftmin"]) - z * F) < 1e-5
    if any(abs(V - float(s["need_rad_s"])) < 1e-5 for s in sq):
        continue  # a need on the grid: rounding of the CSV decides
    ok = [s for s in sq if float(s["need_rad_s"]) <= V]
    if V < need_min:
        assert z == 0 and r["zmp_step_length_m"] in ("", "0", "0.000"), (V, z)
    else:
        b = max(ok, key=lambda s: float(s["speed_mps"]))
        assert abs(z - float(b["speed_mps"])) < 1e-7, (V, z, b)
        assert abs(float(r["zmp_step_length_m"]) - float(b["step_length_m"])) < 1e-9
    faster |= z > c
out = open(f"{d}/c.txt").read()
m = re.search(r"feasibility threshold of the two-at-a-time gait: ([0-9.]+) rad/s", out)
assert m and abs(float(m.group(1)) - need_min) < 1e-3, out
if faster:
    assert "windows where the two-at-a-time gait is faster (paper: 1.62 to 3.62 rad/s): " in out, out
else:
    assert ("none: the two-at-a-time gait is slower than the crawl at every limit in [0.5, 8] rad/s" in out), out
assert re.search(r"largest ratio two-at-a-time / crawl: [0-9.]+ at [0-9.]+ rad/s", out), out
PY

set +e
"$TOOL" zmp > /dev/null 2> "$TMP/e1"; c1=$?
"$TOOL" zmp --out "$TMP/x" --bogus > /dev/null 2> "$TMP/e2"; c2=$?
"$TOOL" zmp --out > /dev/null 2> "$TMP/e3"; c3=$?
"$TOOL" compare --out "$TMP/x" --crawl-ftmin-per-rad-s -1 > /dev/null 2> "$TMP/e4"; c4=$?
"$TOOL" compare --out "$TMP/x" --crawl-ftmin-per-rad-s abc > /dev/null 2> "$TMP/e5"; c5=$?
"$TOOL" compare --out "$TMP/x" --crawl-method vi > /dev/null 2> "$TMP/e6"; c6=$?
"$TOOL" compare > /dev/null 2> "$TMP/e7"; c7=$?
"$TOOL" zmp --quick --out "$TMP/x" --tables "$TMP/nothing-here" > /dev/null 2> "$TMP/e8"; c8=$?
set -e
for k in 1 2 3 4 5 6 7; do
  eval "c=\$c$k"
  [ "$c" = 2 ] || fail "bad arguments case $k exited $c, expected 2"
  [ -s "$TMP/e$k" ] || fail "bad arguments case $k printed no message"
done
[ "$c8" = 1 ] || fail "a missing IK table exited $c8, expected 1"
grep -q "rsp-precompute ik --family 6" "$TMP/e8" || fail "missing-table message does not say how to build it"
echo "figures_zmp.sh: OK"
