#!/usr/bin/env bash
# rsp-precompute vi + rsp-crawl on a small mesh: the VI tables verify, every
# method (the OMPL RRT baseline too, reproducible with its seed) gives a
# feasible cycle whose JSON obeys eq. (4) and the units and
# carries the limits it is timed at, the polish is used (or says why not),
# the exported trajectory replays exactly the reported speed with no joint
# above v_max or a_max, --amax inf --no-zmp reproduces the saturation rule's
# speed of rsp before the time scaling, and bad input exits 2 (1 for missing
# tables) with a message.
# Usage: crawl.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
source "$2/test/support/check_png.sh"
BUILD=$1
PRE="$BUILD/tools/rsp-precompute"
CRAWL="$BUILD/tools/rsp-crawl"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$PRE" ] && [ -x "$CRAWL" ] || fail "tools not built"

"$PRE" vi --family 3 --step-height 0.06 --vmax 1 --out "$TMP/vi" --x 0:0.8:0.04 --y -0.49:-0.41:0.04 \
    --z-levels 2 --lengths 0.56:0.64:0.04 --candidates 8 --quiet || fail "rsp-precompute vi failed"
"$PRE" verify "$TMP/vi.policy.rspt" > "$TMP/verify.txt" || fail "verify of the VI pair failed"
grep -q "^OK " "$TMP/verify.txt" || fail "verify did not say OK"

check_json() { # file method
python3 - "$1" "$2" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["method"] == sys.argv[2], j["method"]
for k in ("step_length", "t_swing", "t_lift", "t_lower", "t_shift", "speed_ftmin", "speed_mps", "cycle_time"):
    assert isinstance(j[k], float) and j[k] > 0, (k, j[k])
assert abs(j["cycle_time"] - (sum(j["t_swing_each"]) + j["t_shift"])) < 1e-9
assert j["vmax"] == 1 and j["amax"] == 20 and j["zmp_constraint"] is True, (j["vmax"], j["amax"])
assert 0 < j["limit_use"] <= 1, j["limit_use"]
t = j["timing"]
assert t["checked_1ms"] and t["peak_speed"] <= 1 + 1e-9 and t["peak_accel"] <= 20 + 1e-9, t
assert t["min_zmp_margin"] > 0, t
# eq. (4) over the stride: the swing's span plus the body's advance in a swing
assert 0 <= j["swing_advance"] <= j["step_length"] / 3 and j["cycle"] in ("paper", "moving"), j["swing_advance"]
assert (j["swing_advance"] > 0) == (j["cycle"] == "moving"), (j["cycle"], j["swing_advance"])
assert abs(j["stride"] - (j["step_length"] + j["swing_advance"])) < 1e-12
assert abs(j["speed_mps"] - j["stride"] / j["cycle_time"]) < 1e-12
assert abs(j["speed_ftmin"] - j["speed_mps"] * 60 / 0.3048) < 1e-9
assert abs(j["t_swing"] - (j["t_lift"] + j["t_free"] + j["t_lower"])) < 1e-9
print(j["speed_ftmin"])
PY
}
"$CRAWL" --vmax 1 --method vi --vi "$TMP/vi" --json > "$TMP/vi.json" || fail "rsp-crawl vi failed"
v_vi=$(check_json "$TMP/vi.json" vi) || fail "vi JSON wrong"
"$CRAWL" --vmax 1 --method gradient-vi --vi "$TMP/vi" --iterations 15 --seed 3 --json > "$TMP/g.json" \
    || fail "rsp-crawl gradient-vi failed"
v_g=$(check_json "$TMP/g.json" gradient-vi) || fail "gradient-vi JSON wrong"
python3 -c "import sys; assert float(sys.argv[2]) >= float(sys.argv[1]) - 1e-9" "$v_vi" "$v_g" \
    || fail "gradient-vi ($v_g) slower than its VI start ($v_vi)"
# The same seed gives the same answer.
"$CRAWL" --vmax 1 --method gradient-vi --vi "$TMP/vi" --iterations 15 --seed 3 --json > "$TMP/g2.json"
python3 -c "import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); assert a['speed_mps']==b['speed_mps']" \
    "$TMP/g.json" "$TMP/g2.json" || fail "gradient search not reproducible"
# The OMPL baseline: a checked cycle, the same for the same seed, another
# for another seed.
"$CRAWL" --vmax 1 --method rrt --vi "$TMP/vi" --seed 4 --json > "$TMP/r.json" || fail "rsp-crawl rrt failed"
v_r=$(check_json "$TMP/r.json" rrt) || fail "rrt JSON wrong"
"$CRAWL" --vmax 1 --method rrt --vi "$TMP/vi" --seed 4 --json > "$TMP/r2.json"
"$CRAWL" --vmax 1 --method rrt --vi "$TMP/vi" --seed 5 --json > "$TMP/r3.json" || fail "rsp-crawl rrt seed 5 failed"
python3 - "$TMP/r.json" "$TMP/r2.json" "$TMP/r3.json" <<'PY' || fail "rrt not reproducible, or its report wrong"
import json, sys
a, b, c = (json.load(open(f)) for f in sys.argv[1:])
assert a["speed_mps"] == b["speed_mps"] and a["rrt"] == {**b["rrt"], "seconds": a["rrt"]["seconds"]}
assert a["rrt"]["planner"] == "RRT-Connect" and a["rrt"]["seed"] == 4 and a["rrt"]["message"] == "solved"
assert a["rrt"]["length_smoothed_rad"] <= a["rrt"]["length_raw_rad"] and not a["rrt"]["timed_out"]
assert c["rrt"]["seed"] == 5 and c["rrt"]["length_raw_rad"] != a["rrt"]["length_raw_rad"]
PY
"$CRAWL" --vmax 1 --method polish --vi "$TMP/vi" --iterations 15 --json --trajectory-out "$TMP/traj.csv" \
    --cycles 2 > "$TMP/p.json" || fail "rsp-crawl polish failed"
v_p=$(check_json "$TMP/p.json" polish) || fail "polish JSON wrong"
python3 - "$TMP/p.json" "$TMP/traj.csv" <<'PY' || fail "polish report or trajectory wrong"
import csv, json, sys
j = json.load(open(sys.argv[1]))
p = j["polish"]
assert p["hessian"] == "limited-memory"
assert p["polished"] in (True, False) and p["message"]
if p["polished"]:
    assert p["t_swing_after"] < p["t_swing_before"], p
# no step length given: the length search, the fastest of its full runs kept
S = j["length_search"]
assert len(S) == 3 and all(s["vi_polish_ftmin"] > 0 for s in S), S
full = [s for s in S if s["polish_ftmin"] is not None]
assert 1 <= len(full) <= 3
best = max(full, key=lambda s: s["polish_ftmin"])
assert abs(best["step_length"] - j["step_length"]) < 1e-9 and abs(best["polish_ftmin"] - j["speed_ftmin"]) < 1e-9, (best, j["speed_ftmin"])
rows = list(csv.reader(open(sys.argv[2])))
head, data = rows[0], [list(map(float, r)) for r in rows[1:]]
want = ["t", "body_x", "body_y", "body_z", "body_yaw"] + [f"{l}_q{k}" for l in ("FR", "FL", "RR", "RL") for k in range(1, 8)]
assert head == want, head
T = data[-1][0]
assert abs(T - 2 * j["cycle_time"]) < 1e-8, (T, j["cycle_time"])
speed = (data[-1][1] - data[0][1]) / (data[-1][0] - data[0][0])
assert abs(speed - j["speed_mps"]) < 1e-8, (speed, j["speed_mps"])
worst = 0.0
for a, b in zip(data, data[1:]):
    dt = b[0] - a[0]
    assert 0 < dt <= 0.01 + 1e-9
    worst = max(worst, max(abs(y - x) / dt for x, y in zip(a[5:], b[5:])))
assert worst <= j["vmax"] * (1 + 1e-6), worst
# second differences of the export: within the acceleration limit
acc = 0.0
for a, b, c in zip(data, data[1:], data[2:]):
    h1, h2 = b[0] - a[0], c[0] - b[0]
    if abs(h1 - h2) > 1e-12:
        continue
    acc = max(acc, max(abs(z - 2 * y + x) / (h1 * h1) for x, y, z in zip(a[5:], b[5:], c[5:])))
assert acc <= j["amax"] * (1 + 1e-6), acc
PY
# vi-polish: the table path polished directly (the on-request planner).
"$CRAWL" --vmax 1 --method vi-polish --vi "$TMP/vi" --json > "$TMP/vp.json" || fail "rsp-crawl vi-polish failed"
v_vp=$(check_json "$TMP/vp.json" vi-polish) || fail "vi-polish JSON wrong"
python3 -c "import sys; assert float(sys.argv[2]) >= float(sys.argv[1]) - 1e-9" "$v_vi" "$v_vp" \
    || fail "vi-polish ($v_vp) slower than vi ($v_vi)"
# The paper's cycle (--cycle paper): the body still in every swing, slower
# than the moving-body default at the same step length.
L_vi=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['step_length'])" "$TMP/vi.json")
"$CRAWL" --vmax 1 --method vi --vi "$TMP/vi" --cycle paper --step-length "$L_vi" --json > "$TMP/vi_paper.json" \
    || fail "rsp-crawl --cycle paper failed"
check_json "$TMP/vi_paper.json" vi > /dev/null || fail "paper-cycle JSON wrong"
python3 - "$TMP/vi_paper.json" "$TMP/vi.json" <<'PY' || fail "paper cycle vs moving cycle"
import json, sys
p, m = (json.load(open(f)) for f in sys.argv[1:])
assert p["cycle"] == "paper" and p["swing_advance"] == 0 and p["stride"] == p["step_length"], p
assert m["cycle"] == "moving" and m["t_shift"] < 0.5 * p["t_shift"], (m["t_shift"], p["t_shift"])
assert m["speed_mps"] > 1.2 * p["speed_mps"], (m["speed_ftmin"], p["speed_ftmin"])
PY
# The paper's saturation rule through the time scaling (--amax inf --no-zmp)
# reproduces the crawl timing of rsp before the time scaling (a7ec69a) on
# this mesh: VI_SATURATION_FTMIN, within 0.1 %.
"$CRAWL" --vmax 1 --method vi --vi "$TMP/vi" --amax inf --no-zmp --cycle paper --json > "$TMP/sat.json" \
    || fail "rsp-crawl --amax inf --no-zmp failed"
python3 - "$TMP/sat.json" "$TMP/vi_paper.json" <<'PY' || fail "saturation timing differs from the rule's"
import json, sys
s, d = (json.load(open(f)) for f in sys.argv[1:])
VI_SATURATION_FTMIN = 13.12227957748312  # rsp-crawl of a7ec69a on this mesh
assert s["amax"] == "inf" and s["zmp_constraint"] is False, (s["amax"], s["zmp_constraint"])
assert abs(s["speed_ftmin"] - VI_SATURATION_FTMIN) <= 1e-3 * VI_SATURATION_FTMIN, s["speed_ftmin"]
assert s["timing"]["min_zmp_margin"] is None
# the limits cost the crawl time: the default timing is slower
assert d["cycle_time"] > s["cycle_time"] * 1.05, (d["cycle_time"], s["cycle_time"])
PY
# Bad input.
expect() { # code args...
  local want=$1; shift
  set +e; "$CRAWL" "$@" > "$TMP/out" 2> "$TMP/err"; local got=$?; set -e
  [ "$got" = "$want" ] || fail "rsp-crawl $* exited $got, expected $want"
  [ -s "$TMP/err" ] || fail "rsp-crawl $* printed no message"
}
expect 2 --method vi --vi "$TMP/vi"
expect 2 --vmax 0 --vi "$TMP/vi"
expect 2 --vmax nan --vi "$TMP/vi"
expect 2 --vmax 1 --method fastest --vi "$TMP/vi"
expect 2 --vmax 1 --method rrt --vi "$TMP/vi" --rrt-iterations 0
expect 2 --vmax 1 --vi "$TMP/vi" --obstacle 1,2,3
expect 2 --vmax 1 --vi "$TMP/vi" --obstacle 1,2,3,0.1,0,0.1
# a box over the whole robot: no cycle clears it, and every method says so
for m in vi rrt; do
  expect 1 --vmax 1 --method $m --vi "$TMP/vi" --obstacle 0.3,0,0.5,4,4,2
  grep -q "obstacle box\|not a valid state" "$TMP/err" || fail "rsp-crawl $m inside a box: $(cat "$TMP/err")"
  grep -q "; in the paper's cycle: crawl planner: " "$TMP/err" || fail "rsp-crawl $m: both cycles' reasons: $(cat "$TMP/err")"
done
# a box the FR frame sees swept over the moving body's advance: no rrt swing
# in the moving cycle, one in the paper's, and the report says it fell back
"$CRAWL" --vmax 1 --method rrt --vi "$TMP/vi" --seed 3 --obstacle 0.62,-0.41,0.21,0.06,0.06,0.06 --json \
    > "$TMP/rb.json" || fail "rsp-crawl rrt beside a box failed"
check_json "$TMP/rb.json" rrt > /dev/null || fail "rrt beside a box: JSON wrong"
python3 - "$TMP/rb.json" <<'PY' || fail "the fall-back to the paper's cycle is not reported"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["cycle"] == "paper" and j["swing_advance"] == 0, (j["cycle"], j["swing_advance"])
assert "not a valid state" in j["cycle_fallback"], j.get("cycle_fallback")
PY
# a box far away changes nothing; the snapshot draws the swing with it
"$CRAWL" --vmax 1 --method rrt --vi "$TMP/vi" --seed 4 --obstacle 30,30,1,1,1,1 --json \
    --snapshot "$TMP/box.png" > "$TMP/r4.json" || fail "rsp-crawl rrt with a far box failed"
check_png "$TMP/box.png" 20000 || fail "no snapshot of the crawl with its box"
python3 -c "import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); assert a['speed_mps']==b['speed_mps']" \
    "$TMP/r.json" "$TMP/r4.json" || fail "a far box changed the rrt crawl"
expect 2 --vmax 1 --vi "$TMP/vi" --step-length 0.9
expect 2 --vmax 1 --vi "$TMP/vi" --cycle sideways
expect 2 --vmax 1 --vi "$TMP/vi" --cycle paper --swing-advance 0.1
expect 2 --vmax 1 --vi "$TMP/vi" --swing-advance -0.1
expect 2 --vmax 1 --method vi --vi "$TMP/vi" --step-length 0.6 --swing-advance 0.19999
grep -q "swing advance 0.19999 m past 0.198667 m at L = 0.600 m (each shift keeps 0.001 m)" "$TMP/err" \
    || fail "advance past (L - 4 mm)/3: $(cat "$TMP/err")"
# a given advance: the lengths whose shifts cannot keep 1 mm are skipped;
# 0 is the paper's cycle, asked for, not a fall-back
"$CRAWL" --vmax 1 --method vi --vi "$TMP/vi" --swing-advance 0.19 --json > "$TMP/b02.json" \
    || fail "rsp-crawl --swing-advance 0.19 failed"
"$CRAWL" --vmax 1 --method vi --vi "$TMP/vi" --swing-advance 0 --json > "$TMP/b0.json" \
    || fail "rsp-crawl --swing-advance 0 failed"
python3 - "$TMP/b02.json" "$TMP/b0.json" <<'PY' || fail "a given swing advance"
import json, sys
a, z = (json.load(open(f)) for f in sys.argv[1:])
assert a["step_length"] > 0.56 + 1e-9 and a["swing_advance"] == 0.19 and a["cycle"] == "moving", a  # 0.56 skipped
assert a["timing"]["zmp_margin"] == 0.03, a["timing"]
assert z["cycle"] == "paper" and z["swing_advance"] == 0 and "cycle_fallback" not in z, z
assert z["timing"]["zmp_margin"] == 0.01, z["timing"]
PY
expect 2 --vmax 1 --vi "$TMP/vi" --family 6
expect 2 --vmax 1 --vi "$TMP/vi" --dt 0.5
expect 2 --vmax 1 --vi "$TMP/vi" --amax 0
expect 2 --vmax 1 --vi "$TMP/vi" --amax -inf
expect 2 --vmax 1 --vi "$TMP/vi" --amax nan
expect 1 --vmax 1 --tables "$TMP/nothing-here"
grep -q "make tables" "$TMP/err" || fail "missing-table message does not say how to build them"
echo "crawl.sh: OK (vi $v_vi, gradient-vi $v_g, polish $v_p, rrt $v_r ft/min)"
