#!/usr/bin/env bash
# rsp-zmp on a reduced family-6 IK table (the default grid's points around
# the gait, as test/support/gait_table.c): a plan at a given step length is
# feasible and within the limit with a JSON report that obeys the units; the
# exported trajectory has rsp-crawl's columns, a row every dt up to exactly
# the plan's end, walks cycles x L and never moves a joint faster than v_max;
# the sqrt rule's step-length sweep says plainly when no step length is
# feasible at the limit and otherwise picks one within it; the optimal
# timing (the default) uses at least half the steady cycle at the speed
# limit at 1.62 rad/s and exports a trajectory within v_max and a_max, with
# its shape from the shape table where the table covers the limit; bad
# input exits 2 (1 for a missing table) with a message.
# Usage: zmp.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
PRE="$BUILD/tools/rsp-precompute"
CRAWL="$BUILD/tools/rsp-crawl"
ZMP="$BUILD/tools/rsp-zmp"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$PRE" ] && [ -x "$CRAWL" ] && [ -x "$ZMP" ] || fail "tools not built"

"$PRE" ik --family 6 --out "$TMP/ik_family6.rspt" --x 0.28:0.84:0.04 --y -0.62:-0.34:0.035 \
    --z -0.725:-0.5:0.025 --quiet || fail "rsp-precompute ik failed"
# rsp-crawl's trajectory header, from a crawl on a small VI mesh (as crawl.sh).
"$PRE" vi --family 3 --step-height 0.06 --vmax 1 --out "$TMP/vi" --x 0:0.8:0.04 --y -0.49:-0.41:0.04 \
    --z-levels 2 --lengths 0.56:0.64:0.04 --candidates 8 --quiet || fail "rsp-precompute vi failed"
"$CRAWL" --vmax 1 --method vi --vi "$TMP/vi" --trajectory-out "$TMP/crawl.csv" > /dev/null || fail "rsp-crawl failed"

# A given step length, with its trajectory at the default dt and at one that
# does not divide the duration.
"$ZMP" --vmax 1.5 --timing sqrt --step-length 0.1 --tables "$TMP" --json --trajectory-out "$TMP/traj.csv" > "$TMP/a.json" \
    || fail "rsp-zmp --vmax 1.5 --step-length 0.1 failed"
"$ZMP" --vmax 1.5 --timing sqrt --step-length 0.1 --tables "$TMP" --cycles 2 --dt 0.0075 --json \
    --trajectory-out "$TMP/traj2.csv" > "$TMP/b.json" || fail "rsp-zmp --cycles 2 --dt 0.0075 failed"
python3 - "$TMP" <<'PY' || fail "report or trajectory wrong"
import csv, json, sys
d = sys.argv[1]
for name, traj, dt, cycles in (("a", "traj", 0.01, 4), ("b", "traj2", 0.0075, 2)):
    j = json.load(open(f"{d}/{name}.json"))
    assert j["feasible"] is True and j["within_limit"] is True and j["reason"] is None, j
    assert j["chosen_from_sweep"] is False and j["cycles"] == cycles and j["family"] == 6
    L, ph = j["step_length"], j["phases"]
    assert abs(L - 0.1) < 1e-12
    assert abs(ph["cycle"] - 2 * (ph["t_swing"] + ph["t_transfer"])) < 1e-12
    assert 0 < ph["t_lift"] < ph["t_swing"] / 2
    assert abs(j["speed_mps"] - L / ph["cycle"]) < 1e-9, j["speed_mps"]
    assert abs(j["speed_ftmin"] - j["speed_mps"] * 60 / 0.3048) < 1e-9
    assert 0 < j["need"] <= j["peak_joint_velocity"] <= 1.5, (j["need"], j["peak_joint_velocity"])
    assert j["peak_joint"][:2] in ("FR", "FL", "RR", "RL") and j["peak_joint"][3] == "q", j["peak_joint"]
    z = j["zmp"]
    assert z["min_margin"] > 0 and z["min_margin_steady"] >= z["min_margin"], z
    for k in ("bias_x", "bias_y", "std_x", "std_y", "max_error"):
        assert isinstance(z[k], float), (k, z[k])
    assert j["map"]["monotonic"] is True and j["map"]["min_slope"] > 0
    assert j["map"]["off_min"] <= j["map"]["off_max"]
    assert j["min_clearance"] > 0 and 0.4 < j["z_c"] < 0.8
    assert j["com_map_error"] >= 0 and j["com_map_error_nominal"] >= 0 and j["periodicity"] >= 0
    assert j["samples"] > 1 and j["duration"] > cycles * ph["cycle"]
    assert j["trajectory"] == f"{d}/{traj}.csv", j["trajectory"]

    rows = list(csv.reader(open(f"{d}/{traj}.csv")))
    head, data = rows[0], [list(map(float, r)) for r in rows[1:]]
    assert head == next(csv.reader(open(f"{d}/crawl.csv"))), head
    assert len(head) == 33 and all(len(r) == 33 for r in data)
    assert data[0][0] == 0.0
    assert abs(data[-1][0] - j["duration"]) < 1e-9, (data[-1][0], j["duration"])
    for k, r in enumerate(data[:-1]):
        assert abs(r[0] - k * dt) < 1e-8, (k, r[0])
    assert 0 < data[-1][0] - data[-2][0] <= dt + 1e-9
    assert abs(data[-1][1] - cycles * L) < 0.05, (data[-1][1], cycles * L)
    assert abs(data[-1][1] - data[0][1] - cycles * L) < 0.05, (data[0][1], data[-1][1])
    worst = 0.0
    for a, b in zip(data, data[1:]):
        worst = max(worst, max(abs(y - x) for x, y in zip(a[5:], b[5:])) / (b[0] - a[0]))
    assert worst <= j["vmax"] * (1 + 1e-6), worst
    assert worst <= j["peak_joint_velocity"] * (1 + 1e-6), (worst, j["peak_joint_velocity"])
PY

# The sweep (a few seconds each): nothing at 0.8 rad/s (the gait needs
# ~1.1), a step length within 1.3 rad/s otherwise.
set +e; "$ZMP" --vmax 0.8 --timing sqrt --tables "$TMP" > "$TMP/slow.txt" 2> "$TMP/slow.err"; c=$?; set -e
[ "$c" = 1 ] || fail "rsp-zmp --vmax 0.8 exited $c, expected 1"
grep -q "no step length is feasible at 0.80 rad/s: the gait needs at least 1\.[0-9]* rad/s (at L = 0\.[0-9]* m)" \
    "$TMP/slow.txt" || fail "rsp-zmp --vmax 0.8 does not say that no step length is feasible: $(cat "$TMP/slow.txt")"
"$ZMP" --vmax 1.3 --timing sqrt --tables "$TMP" --json > "$TMP/s.json" || fail "rsp-zmp --vmax 1.3 (sweep) failed"
python3 - "$TMP/s.json" <<'PY' || fail "sweep choice wrong"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["chosen_from_sweep"] is True and j["feasible"] is True and j["within_limit"] is True, j
L = j["step_length"]
assert 0.02 - 1e-12 <= L <= 0.40 + 1e-12 and abs(L * 100 - round(L * 100)) < 1e-9, L
assert j["sweep_need"] <= 1.3 and j["need"] <= 1.3 and j["peak_joint_velocity"] <= 1.3, j
s = j["sweep"]
assert s["points"] == 39 and 0 < s["feasible_points"] <= 39
assert 1.0 < s["min_need"] <= j["sweep_need"], s
# The fastest within the limit: longer than the minimum-need step length.
assert L > s["min_need_step_length"], (L, s)
assert abs(j["speed_mps"] - L / j["phases"]["cycle"]) < 1e-9
PY

# The optimal timing (the default): at 1.62 rad/s the fastest re-timed plan
# uses the speed budget, and its export stays within v_max and a_max.
"$ZMP" --vmax 1.62 --tables "$TMP" --json --trajectory-out "$TMP/opt.csv" > "$TMP/o.json" \
    || fail "rsp-zmp --vmax 1.62 (optimal) failed"
python3 - "$TMP/o.json" "$TMP/opt.csv" "$TMP/a.json" <<'PY' || fail "optimal report or trajectory wrong"
import csv, json, sys
j, a = json.load(open(sys.argv[1])), json.load(open(sys.argv[3]))
assert j["timing_rule"] == "optimal" and j["feasible"] and j["within_limit"], j.get("reason")
assert j["vmax"] == 1.62 and j["amax"] == 20, (j["vmax"], j["amax"])
assert j["limit_use"] >= 0.5, j["limit_use"]
assert 0 <= a["limit_use"] < 0.5, a["limit_use"]            # the sqrt rule leaves most of it
assert j["search"]["evaluations"] >= 10 and j["search"]["feasible_evaluations"] >= 1, j["search"]
assert j["bound_by"]["zmp"] > 0 and j["bound_by"]["accel"] > 0, j["bound_by"]
assert 25.0 < j["speed_ftmin"] < 50.0, j["speed_ftmin"]
assert abs(j["speed_mps"] - j["step_length"] / j["phases"]["cycle"]) < 1e-9
assert j["min_zmp_margin_timed"] > 0 and j["peak_joint_acceleration"] <= 20 + 1e-9
rows = [list(map(float, r)) for r in list(csv.reader(open(sys.argv[2])))[1:]]
v = acc = 0.0
for p, q, r in zip(rows, rows[1:], rows[2:]):
    h1, h2 = q[0] - p[0], r[0] - q[0]
    v = max(v, max(abs(y - x) / h1 for x, y in zip(p[5:], q[5:])))
    if abs(h1 - h2) < 1e-12:
        acc = max(acc, max(abs(z - 2 * y + x) / h1 ** 2 for x, y, z in zip(p[5:], q[5:], r[5:])))
assert v <= 1.62 * (1 + 1e-6) and acc <= 20 * (1 + 1e-6), (v, acc)
assert abs(rows[-1][0] - j["duration"]) < 1e-9
PY
"$ZMP" --vmax 1.62 --amax inf --step-length 0.2 --tables "$TMP" --json > "$TMP/oi.json" \
    || fail "rsp-zmp --amax inf failed"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['amax']=='inf' and j['step_length']==0.2" \
    "$TMP/oi.json" || fail "--amax inf not reported as \"inf\" or --step-length not kept"

# The shape table: at 1.62 rad/s the shape of its 1.5 rad/s point, built and
# checked at 1.62; --search ignores it; below its grid the search runs and
# says why the table was not used; `verify` checks it with its IK table.
"$PRE" zmp-shapes --ik "$TMP/ik_family6.rspt" --out "$TMP/zmp_shapes_family6_h060.rspt" --vmax 1.5:1.75:0.25 \
    --amax 20 --quiet || fail "rsp-precompute zmp-shapes failed"
"$PRE" verify "$TMP/zmp_shapes_family6_h060.rspt" > "$TMP/verify.txt" || fail "verify of the shape table failed"
grep -q "2 with a feasible shape" "$TMP/verify.txt" || fail "verify summary: $(tail -2 "$TMP/verify.txt")"
"$ZMP" --vmax 1.62 --tables "$TMP" --json > "$TMP/t.json" || fail "rsp-zmp with the shape table failed"
"$ZMP" --vmax 1.62 --tables "$TMP" --json --search > "$TMP/s.json" || fail "rsp-zmp --search failed"
"$ZMP" --vmax 1.62 --amax 15 --tables "$TMP" --json > "$TMP/u.json" || fail "rsp-zmp below the table failed"
python3 - "$TMP" <<'PY' || fail "shape table use wrong"
import json, sys
d = sys.argv[1]
t, s, u = (json.load(open(f"{d}/{n}.json")) for n in "tsu")
assert t["search"]["shape_source"] == "table" and t["search"]["table_vmax"] == 1.5, t["search"]
assert t["search"]["table_amax"] == 20 and t["search"]["evaluations"] == 0, t["search"]
assert t["feasible"] and t["within_limit"] and t["limit_use"] >= 0.5, (t.get("reason"), t["limit_use"])
assert s["search"]["shape_source"] == "search" and s["search"]["evaluations"] >= 10, s["search"]
assert 0.97 * s["speed_mps"] < t["speed_mps"], (t["speed_mps"], s["speed_mps"])
assert u["search"]["shape_source"] == "search" and "below the grid" in u["search"]["table_not_used"], u["search"]
PY
rm "$TMP/zmp_shapes_family6_h060.rspt"

# Bad input.
expect() { # code args...
  local want=$1; shift
  set +e; "$ZMP" "$@" > "$TMP/out" 2> "$TMP/err"; local got=$?; set -e
  [ "$got" = "$want" ] || fail "rsp-zmp $* exited $got, expected $want"
  [ -s "$TMP/err" ] || fail "rsp-zmp $* printed no message"
  [ "$(wc -l < "$TMP/err")" -le 2 ] || fail "rsp-zmp $* printed more than a short message"
}
expect 2 --vmax 1 --step-length 0.1 --tables "$TMP" --bogus
expect 2 --step-length 0.1 --tables "$TMP"
expect 2 --vmax abc --step-length 0.1 --tables "$TMP"
expect 2 --vmax 0 --step-length 0.1 --tables "$TMP"
expect 2 --vmax nan --step-length 0.1 --tables "$TMP"
expect 2 --vmax 1 --timing bogus --step-length 0.1 --tables "$TMP"
expect 2 --vmax 1 --step-length 5 --tables "$TMP"
expect 2 --vmax 1 --step-length 0.1 --tables "$TMP" --dt 0.5
expect 2 --vmax 1 --step-length 0.1 --tables "$TMP" --amax 0
expect 2 --vmax 1 --step-length 0.1 --tables "$TMP" --amax 1e9
expect 2 --vmax 1 --step-length 0.1 --tables "$TMP" --cycles 0
expect 2 --vmax 1 --step-length 0.1 --tables "$TMP" --family 9
expect 2 --vmax 1 --step-length 0.1 --tables "$TMP" --vmax
expect 1 --vmax 1 --step-length 0.1 --tables "$TMP/nothing-here"
grep -q "make tables" "$TMP/err" || fail "missing-table message does not say how to build them"
grep -q "ik_family6.rspt" "$TMP/err" || fail "missing-table message does not name the file"
echo "zmp.sh: OK"
