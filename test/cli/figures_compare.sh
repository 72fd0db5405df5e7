#!/usr/bin/env bash
# rsp-figures compare --quick (Fig. 12, every gait planned at each limit) on
# small tables (a reduced family-6 IK table, test/support/gait_table.h, and
# the small family-3 VI mesh of crawl.sh): CSV header and the five limits,
# the units, the paper's linear crawl, the crawl at 1 rad/s and the optimal
# two-at-a-time gait at 1.62 rad/s in their ranges and more than twice the
# sqrt-rule one, the optimal curve non-decreasing in V, the printed table,
# windows and thresholds consistent with the CSV, a real PNG; --amax inf
# reaches both planned gaits (faster at 5 rad/s); bad arguments exit 2,
# a missing VI table 1.
# Usage: figures_compare.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
source "$2/test/support/check_png.sh"
TOOL="$BUILD/tools/rsp-figures"
PRE="$BUILD/tools/rsp-precompute"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$TOOL" ] && [ -x "$PRE" ] || fail "tools not built"

mkdir "$TMP/tab" "$TMP/ik-only"
"$PRE" ik --family 6 --out "$TMP/tab/ik_family6.rspt" --x 0.28:0.84:0.04 --y -0.62:-0.34:0.035 \
    --z -0.725:-0.5:0.025 --quiet || fail "rsp-precompute ik failed"
cp "$TMP/tab/ik_family6.rspt" "$TMP/ik-only/"
"$PRE" vi --family 3 --step-height 0.06 --vmax 1 --out "$TMP/tab/vi_family3_h060" --x 0:0.8:0.04 \
    --y -0.49:-0.41:0.04 --z-levels 2 --lengths 0.56:0.64:0.04 --candidates 8 --quiet || fail "rsp-precompute vi failed"
for a in 20 inf; do
  "$TOOL" compare --quick --amax $a --out "$TMP/c$a" --tables "$TMP/tab" > "$TMP/c$a.txt" 2> "$TMP/c$a.err" \
      || { cat "$TMP/c$a.err" >&2; fail "rsp-figures compare --amax $a failed"; }
done
"$TOOL" compare --quick --cycle paper --out "$TMP/cpaper" --tables "$TMP/tab" > "$TMP/cpaper.txt" 2> "$TMP/cpaper.err" \
    || { cat "$TMP/cpaper.err" >&2; fail "rsp-figures compare --cycle paper failed"; }
grep -q "the paper's cycle" "$TMP/cpaper.txt" && grep -q "the moving-body cycle" "$TMP/c20.txt" \
    || fail "the crawl's cycle is not named"
python3 - "$TMP/cpaper/fig12_speed_vs_limit.csv" "$TMP/c20/fig12_speed_vs_limit.csv" <<'PY' \
    || fail "the moving-body crawl is not faster than the paper's at every limit"
import csv, sys
p, m = (list(csv.DictReader(open(f))) for f in sys.argv[1:])
assert [r["v_limit_rad_s"] for r in p] == [r["v_limit_rad_s"] for r in m]
for a, b in zip(p, m):
    assert float(b["crawl_speed_mps"]) > 1.2 * float(a["crawl_speed_mps"]) > 0, (a["v_limit_rad_s"], a, b)
PY
for f in fig12_speed_vs_limit.csv fig12_speed_vs_limit.png; do
  [ -s "$TMP/c20/$f" ] || fail "$f missing"
done
check_png "$TMP/c20/fig12_speed_vs_limit.png" 20000 || fail "no proper PNG"
grep -q "^crawl: vi, family 3" "$TMP/c20.txt" || fail "--quick did not plan the crawl by vi"
grep -q "^paper's crawl: 15.04 ft/min per rad/s" "$TMP/c20.txt" || fail "no paper's crawl line"
grep -q "no acceleration limit" "$TMP/cinf.txt" || fail "--amax inf not reported"

python3 - "$TMP" <<'PY' || fail "figure data wrong"
import csv, re, sys
d = sys.argv[1]
H = ("v_limit_rad_s,crawl_speed_mps,crawl_speed_ftmin,crawl_step_length_m,optimal_speed_mps,optimal_speed_ftmin,"
     "optimal_step_length_m,optimal_nominal_t_swing_s,optimal_nominal_t_transfer_s,optimal_lift_share,"
     "optimal_timed_at_rad_s,sqrt_speed_mps,sqrt_speed_ftmin,sqrt_step_length_m,paper_crawl_speed_mps,"
     "paper_crawl_speed_ftmin")
F = 60 / 0.3048

def load(a):
    assert open(f"{d}/c{a}/fig12_speed_vs_limit.csv").readline().strip() == H
    return list(csv.DictReader(open(f"{d}/c{a}/fig12_speed_vs_limit.csv")))

rows = load("20")
V = [float(r["v_limit_rad_s"]) for r in rows]
assert V == [1.0, 1.62, 2.5, 3.62, 5.0], V
g = lambda r, k: float(r[k])
for r in rows:
    v = g(r, "v_limit_rad_s")
    for k in ("crawl", "optimal", "sqrt", "paper_crawl"):
        assert g(r, f"{k}_speed_mps") >= 0, (v, k)
        assert abs(g(r, f"{k}_speed_ftmin") - g(r, f"{k}_speed_mps") * F) < 1e-4, (v, k)
    assert abs(g(r, "paper_crawl_speed_ftmin") - 15.04 * v) < 1e-6, v
    if g(r, "optimal_speed_mps") > 0:
        assert 0.06 - 1e-9 <= g(r, "optimal_step_length_m") <= 0.34 + 1e-9, r
        assert g(r, "optimal_nominal_t_swing_s") > 0 and g(r, "optimal_nominal_t_transfer_s") > 0, r
        assert 0 < g(r, "optimal_lift_share") < 0.5, r
        assert 0 < g(r, "optimal_timed_at_rad_s") <= v + 1e-9, r
    else:
        assert r["optimal_step_length_m"] == "" and r["optimal_timed_at_rad_s"] == "", r
    for k in ("crawl", "sqrt"):
        assert (g(r, f"{k}_speed_mps") > 0) == (r[f"{k}_step_length_m"] != ""), (v, k)
at = {g(r, "v_limit_rad_s"): r for r in rows}
crawl1 = g(at[1.0], "crawl_speed_ftmin")
assert 8 <= crawl1 <= 20, crawl1
opt, sq = g(at[1.62], "optimal_speed_ftmin"), g(at[1.62], "sqrt_speed_ftmin")
assert 25 <= opt <= 50, opt
assert sq > 0 and opt > 2 * sq, (opt, sq)
for k in ("optimal", "sqrt"):  # a plan within a lower limit is within a higher one
    s = [g(r, f"{k}_speed_mps") for r in rows]
    assert all(b >= a * (1 - 1e-9) for a, b in zip(s, s[1:])), (k, s)

out = open(f"{d}/c20.txt").read()
# the printed table: one row per limit, as in the CSV (ft/min to 0.01, m/s to 1e-4)
num = r"\s+([0-9.]+) \(([0-9.]+)\)\s+(?:[0-9.]+|-)\*?\s*\|"
tab = re.findall(r"^\s+([0-9.]+) \|" + num * 3 + r"\s+([0-9.]+) \(([0-9.]+)\)$", out, re.M)
assert len(tab) == 5, tab
for t, r in zip(tab, rows):
    assert abs(float(t[0]) - g(r, "v_limit_rad_s")) < 1e-9, t
    for j, k in enumerate(("crawl", "optimal", "sqrt", "paper_crawl")):
        assert abs(float(t[1 + 2 * j]) - g(r, f"{k}_speed_ftmin")) <= 0.0051, (t, k)
        assert abs(float(t[2 + 2 * j]) - g(r, f"{k}_speed_mps")) <= 0.000051, (t, k)
# windows: every grid limit where a trot is faster lies in a printed window, no other one does
for name, k in (("optimal timing:", "optimal"), ("sqrt timing rule:", "sqrt")):
    line = re.search(r"^  " + re.escape(name) + r"(.*)$", out, re.M).group(1)
    wins = [(float(a), float(b)) for a, b in re.findall(r"([0-9.]+)(?: \([^)]*\))? to ([0-9.]+)", line)]
    for r in rows:
        v, faster = g(r, "v_limit_rad_s"), g(r, f"{k}_speed_mps") > g(r, "crawl_speed_mps")
        assert faster == any(a - 1e-9 <= v <= b + 1e-9 for a, b in wins), (name, v, line)
    assert wins or "none on the grid" in line, line
# thresholds: the first grid limit with a feasible plan
for name, k in (("crawl:", "crawl"), ("optimal two-at-a-time:", "optimal"), ("sqrt two-at-a-time:", "sqrt")):
    line = re.search(r"^  " + re.escape(name) + r"(.*)$", out, re.M).group(1)
    first = [g(r, "v_limit_rad_s") for r in rows if g(r, f"{k}_speed_mps") > 0]
    if not first:
        assert "not feasible on the grid" in line, line
    elif first[0] == V[0]:
        assert line.strip().startswith("below the grid"), line
    else:
        assert line.strip().startswith(f"{first[0]:.2f} rad/s"), line
m = re.search(r"^  sqrt two-at-a-time:.*its minimum need ([0-9.]+) rad/s", out, re.M)
assert m and 1.0 <= float(m.group(1)) <= 1.25, out
assert g(at[1.0], "sqrt_speed_mps") == 0  # below the sqrt rule's minimum need
assert "(paper: 1.62 to 3.62 rad/s)" in out

# --amax inf: the acceleration limit binds both planned gaits at 5 rad/s
free = {float(r["v_limit_rad_s"]): r for r in load("inf")}
for k in ("crawl", "optimal"):
    assert g(free[5.0], f"{k}_speed_mps") > 1.2 * g(at[5.0], f"{k}_speed_mps"), k
for v in V:  # the sqrt rule's durations do not depend on the limits
    assert free[v]["sqrt_speed_mps"] == at[v]["sqrt_speed_mps"], v
PY

set +e
"$TOOL" compare --out "$TMP/x" --amax 0 > /dev/null 2> "$TMP/e1"; c1=$?
"$TOOL" compare --out "$TMP/x" --amax abc > /dev/null 2> "$TMP/e2"; c2=$?
"$TOOL" compare --out "$TMP/x" --crawl-method bogus > /dev/null 2> "$TMP/e3"; c3=$?
"$TOOL" compare --out "$TMP/x" --crawl-ftmin-per-rad-s 15 > /dev/null 2> "$TMP/e4"; c4=$?
"$TOOL" compare --quick > /dev/null 2> "$TMP/e5"; c5=$?
"$TOOL" compare --out > /dev/null 2> "$TMP/e6"; c6=$?
"$TOOL" compare --quick --out "$TMP/x" --tables "$TMP/ik-only" > /dev/null 2> "$TMP/e7"; c7=$?
set -e
for k in 1 2 3 4 5 6; do
  eval "c=\$c$k"
  [ "$c" = 2 ] || fail "bad arguments case $k exited $c, expected 2"
  [ -s "$TMP/e$k" ] || fail "bad arguments case $k printed no message"
done
[ "$c7" = 1 ] || fail "a missing VI table exited $c7, expected 1"
grep -q "make tables" "$TMP/e7" || fail "missing-table message does not say how to build it"
echo "figures_compare.sh: OK"
