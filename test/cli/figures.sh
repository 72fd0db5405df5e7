#!/usr/bin/env bash
# rsp-figures crawl --quick: builds its small VI tables, writes Fig. 8 as CSV
# and a real PNG (gnuplot pngcairo), the methods table with the paper's
# numbers, every method feasible at one step length; bad arguments exit 2.
# Usage: figures.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
source "$2/test/support/check_png.sh"
TOOL="$BUILD/tools/rsp-figures"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$TOOL" ] || fail "$TOOL not built"
"$TOOL" crawl --out "$TMP/fig" --quick > "$TMP/out.txt" 2> "$TMP/err.txt" || { cat "$TMP/err.txt" >&2; fail "rsp-figures crawl failed"; }
for f in fig8_speed_vs_length.csv fig8_speed_vs_length.png crawl_methods.csv crawl_methods.md crawl_polish_vs_length.csv; do
  [ -s "$TMP/fig/$f" ] || fail "$f missing"
done
check_png "$TMP/fig/fig8_speed_vs_length.png" 1000 || fail "no proper PNG"
python3 - "$TMP/fig" <<'PY' || fail "figure data wrong"
import csv, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(f"{d}/fig8_speed_vs_length.csv")))
assert {(r["family"], r["step_height_m"]) for r in rows} == {("3", "0.060"), ("3", "0.100"), ("6", "0.060"), ("6", "0.100")}
ok = [r for r in rows if r["feasible"] == "1"]
assert ok, "no feasible point"
for r in ok:
    v = float(r["speed_mps"]); L = float(r["step_length_m"]); T = float(r["cycle_s"])
    assert v > 0 and abs(v - L / T) < 1e-5 and abs(float(r["speed_ftmin"]) - v * 60 / 0.3048) < 1e-3
# The lower step height gives the faster best gait (the paper's Fig. 8 trend).
for fam in ("3", "6"):
    best = {h: max([float(r["speed_mps"]) for r in ok if r["family"] == fam and r["step_height_m"] == h] or [0])
            for h in ("0.060", "0.100")}
    assert best["0.060"] > best["0.100"], (fam, best)
allrows = list(csv.DictReader(open(f"{d}/crawl_methods.csv")))
assert all(r["speed_ftmin"] for r in allrows), [r["note"] for r in allrows if not r["speed_ftmin"]]
rows = [r for r in allrows if r["length_search"] == "0"]
lengths = sorted({r["step_length_m"] for r in rows})
assert 1 <= len(lengths) <= 3, lengths
assert {r["amax_rad_s2"] for r in rows} == {"20", "inf"}, {r["amax_rad_s2"] for r in rows}
assert {r["cycle"] for r in rows} == {"paper", "moving"}, {r["cycle"] for r in rows}
sp = lambda r: float(r["speed_ftmin"])
for L, am in [(L, am) for L in lengths for am in ("20", "inf")]:
    m = {r["method"]: r for r in rows if r["step_length_m"] == L and r["amax_rad_s2"] == am and r["cycle"] == "paper"}
    mv = {r["method"]: r for r in rows if r["step_length_m"] == L and r["amax_rad_s2"] == am and r["cycle"] == "moving"}
    assert set(m) == set(mv) == {"vi", "gradient-vi", "gradient-heuristic", "polish", "rrt"}, (L, sorted(m), sorted(mv))
    # the OMPL baseline: a real crawl, slower than the polished one, next to the paper's "about 6"
    assert abs(float(m["rrt"]["paper_ftmin"]) - 6.0) < 1e-9 and 0 < sp(m["rrt"])
    assert sp(m["rrt"]) < sp(m["polish"])
    for k, paper in (("vi", 9.04), ("gradient-vi", 12.64), ("gradient-heuristic", 15.04)):
        assert abs(float(m[k]["paper_ftmin"]) - paper) < 1e-9
        assert sp(m[k]) > 0 and mv[k]["paper_ftmin"] == ""
    assert sp(m["gradient-vi"]) >= sp(m["vi"]) - 1e-9
    # the paper's ranking: the search from its zero-yaw start beats the one from the VI path
    assert sp(m["gradient-heuristic"]) >= sp(m["gradient-vi"]) - 1e-9, m
    assert sp(m["polish"]) >= max(sp(m["gradient-vi"]), sp(m["gradient-heuristic"])) - 1e-9
    # the moving-body cycle: the body's advance in the swings lengthens the stride, and every
    # method is faster in it than in the paper's cycle
    for k in m:
        assert float(mv[k]["stride_m"]) > float(mv[k]["step_length_m"]) == float(m[k]["stride_m"]), (k, mv[k])
        assert sp(mv[k]) > sp(m[k]), (k, am, sp(mv[k]), sp(m[k]))
    assert sp(mv["polish"]) >= max(sp(mv["gradient-vi"]), sp(mv["gradient-heuristic"])) - 1e-9
# the default crawl (moving cycle, polish, its own length search): the fastest moving polish
for am in ("20", "inf"):
    s = [r for r in allrows if r["length_search"] == "1" and r["amax_rad_s2"] == am]
    assert len(s) == 1 and s[0]["method"] == "polish" and s[0]["cycle"] == "moving", s
    best = max(sp(r) for r in rows if r["method"] == "polish" and r["cycle"] == "moving" and r["amax_rad_s2"] == am)
    assert sp(s[0]) >= best - 1e-9, (sp(s[0]), best)
PY
set +e
"$TOOL" crawl > /dev/null 2> "$TMP/e1"; c1=$?
"$TOOL" crawl --out "$TMP/x" --iterations -1 > /dev/null 2> "$TMP/e2"; c2=$?
"$TOOL" bogus > /dev/null 2> "$TMP/e3"; c3=$?
set -e
[ "$c1" = 2 ] && [ "$c2" = 2 ] && [ "$c3" = 2 ] || fail "bad arguments exit $c1 $c2 $c3, expected 2"
echo "figures.sh: OK"
