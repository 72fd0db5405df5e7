#!/usr/bin/env bash
# Physics without LCM: rsp-sim-robot --replay of a crawl cycle (value
# iteration, 1 rad/s, the default acceleration limit) in the paper's cycle
# stands and walks as planned; the same trajectory re-timed 3x faster than
# its limits breaks balance, and the physics verdict says so (the check can
# fail). The moving-body cycle (the default) walks as planned too, with its
# centre of pressure at least 5 mm inside the support, and breaks balance
# 3x faster; so does its polished crawl (the fastest method: the Ipopt polish and the
# whole-cycle polish's swing and body pacing), as planned. Bad input is
# refused: a CSV with a wrong column count, a NaN, a model file that does not
# load, an unknown physics parameter.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
SIM="$BUILD/tools/rsp-sim-robot"
"$BUILD/tools/rsp-crawl" --tables "$TABLES" --vmax 1 --method vi --cycle paper --cycles 1 --dt 0.005 \
  --trajectory-out "$LOG/crawl.csv" --json > "$LOG/crawl.json" 2> "$LOG/crawl.err" || lb_fail "rsp-crawl exited $?"
"$BUILD/tools/rsp-crawl" --tables "$TABLES" --vmax 1 --method vi --cycles 1 --dt 0.005 \
  --trajectory-out "$LOG/moving.csv" --json > "$LOG/moving.json" 2> "$LOG/moving.err" \
  || lb_fail "rsp-crawl (moving cycle) exited $?"
"$BUILD/tools/rsp-crawl" --tables "$TABLES" --vmax 1 --method polish --step-length 0.6 --iterations 100 --cycles 1 \
  --dt 0.005 --trajectory-out "$LOG/polished.csv" --json > "$LOG/polished.json" 2> "$LOG/polished.err" \
  || lb_fail "rsp-crawl (polished moving cycle) exited $?"
"$SIM" --replay "$LOG/polished.csv" --json > "$LOG/polished_as_planned.json" 2> "$LOG/polished_as_planned.err" \
  || lb_fail "replay of the polished crawl exited $?"
for c in crawl moving; do
  "$SIM" --replay "$LOG/$c.csv" --json > "$LOG/${c}_as_planned.json" 2> "$LOG/${c}_as_planned.err" \
    || lb_fail "replay of $c exited $?"
  "$SIM" --replay "$LOG/$c.csv" --speedup 3 --json > "$LOG/${c}_fast.json" 2> "$LOG/${c}_fast.err" \
    || lb_fail "replay of $c --speedup 3 exited $?"
done
python3 - "$LOG/crawl_as_planned.json" "$LOG/crawl_fast.json" "$LOG/moving_as_planned.json" "$LOG/moving_fast.json" \
  "$LOG/moving.json" "$LOG/polished_as_planned.json" "$LOG/polished.json" << 'PY' || lb_fail "replay verdicts"
import json, sys
def faults(p):
    f = []
    if p["fell"]: f.append("fell")
    if abs(p["advance_error"]) > 0.03: f.append("advance %+.1f %%" % (100 * p["advance_error"]))
    if p["stance_slip_max_m"] >= 0.005: f.append("slip %.1f mm" % (1e3 * p["stance_slip_max_m"]))
    if p["cop"]["outside_steps"] > 0: f.append("CoP outside the support for %d steps" % p["cop"]["outside_steps"])
    return f
ok, fast, mok, mfast = (json.load(open(a))["physics"] for a in sys.argv[1:5])
plan = json.load(open(sys.argv[5]))
assert not faults(ok), ("as planned", faults(ok))
assert ok["advance_planned_m"] > 0.3, ok["advance_planned_m"]
f = faults(fast)
assert len(f) >= 2, ("3x faster should break balance", f)
print("paper's cycle as planned: advance %+.2f %%, slip %.2f mm; 3x faster: %s"
      % (100 * ok["advance_error"], 1e3 * ok["stance_slip_max_m"], "; ".join(f)))
assert plan["cycle"] == "moving" and plan["swing_advance"] > 0, plan["cycle"]
assert not faults(mok) and mok["cop"]["min_support_margin_m"] >= 0.005, ("moving as planned", faults(mok), mok["cop"])
assert abs(mok["advance_planned_m"] - plan["stride"]) < 1e-3, (mok["advance_planned_m"], plan["stride"])
mf = faults(mfast)
assert mf, "the moving cycle 3x faster should break balance"
print("moving cycle as planned: advance %+.2f %%, slip %.2f mm, CoP %.1f mm inside; 3x faster: %s"
      % (100 * mok["advance_error"], 1e3 * mok["stance_slip_max_m"], 1e3 * mok["cop"]["min_support_margin_m"],
         "; ".join(mf)))
pok = json.load(open(sys.argv[6]))["physics"]
pplan = json.load(open(sys.argv[7]))
assert pplan["cycle"] == "moving" and pplan["polish"]["polished"], (pplan["cycle"], pplan["polish"])
assert pplan["cycle_polish"]["used"], pplan["cycle_polish"]  # the whole-cycle polish's swing and pacing walk too
assert not faults(pok) and pok["cop"]["min_support_margin_m"] >= 0.005, ("polished as planned", faults(pok), pok["cop"])
print("polished moving crawl (%.2f ft/min) as planned: advance %+.2f %%, slip %.2f mm, CoP %.1f mm inside"
      % (pplan["speed_ftmin"], 100 * pok["advance_error"], 1e3 * pok["stance_slip_max_m"],
         1e3 * pok["cop"]["min_support_margin_m"]))
PY
# refused input: exit 2 with the reason, or 1 for a model that does not load
head -n 5 "$LOG/crawl.csv" | sed '3s/,[^,]*$//' > "$LOG/short.csv"
"$SIM" --replay "$LOG/short.csv" > /dev/null 2> "$LOG/short.err" && lb_fail "a short row was accepted"
grep -q "line 3: 32 columns, expected 33" "$LOG/short.err" || lb_fail "short row: $(cat "$LOG/short.err")"
head -n 5 "$LOG/crawl.csv" | sed '4s/^\([^,]*\),[^,]*/\1,nan/' > "$LOG/nan.csv"
"$SIM" --replay "$LOG/nan.csv" > /dev/null 2> "$LOG/nan.err" && lb_fail "a NaN was accepted"
grep -q "line 4, column 2: not a finite number" "$LOG/nan.err" || lb_fail "NaN: $(cat "$LOG/nan.err")"
echo '<mujoco><worldbody><body name="x"></worldbody></mujoco>' > "$LOG/bad.xml"
rc=0; "$SIM" --replay "$LOG/crawl.csv" --model "$LOG/bad.xml" > /dev/null 2> "$LOG/bad.err" || rc=$?
[ "$rc" = 1 ] && grep -q "cannot load the MuJoCo model" "$LOG/bad.err" || lb_fail "bad model: rc $rc, $(cat "$LOG/bad.err")"
"$BUILD/tools/rsp-model" mjcf | sed 's/name="FR_sole" class/name="FR_foot" class/' > "$LOG/nosole.xml"
rc=0; "$SIM" --replay "$LOG/crawl.csv" --model "$LOG/nosole.xml" > /dev/null 2> "$LOG/nosole.err" || rc=$?
[ "$rc" = 1 ] && grep -q "lacks the sole site and geom FR_sole" "$LOG/nosole.err" \
  || lb_fail "model without a sole: rc $rc, $(cat "$LOG/nosole.err")"
rc=0; "$SIM" --replay "$LOG/crawl.csv" --physics kp=-1 > /dev/null 2> "$LOG/kp.err" || rc=$?
[ "$rc" = 2 ] && grep -q "kp must be finite and > 0" "$LOG/kp.err" || lb_fail "kp=-1: rc $rc, $(cat "$LOG/kp.err")"
rc=0; "$SIM" --replay "$LOG/crawl.csv" --physics stiffness=1 > /dev/null 2> "$LOG/name.err" || rc=$?
[ "$rc" = 2 ] && grep -q "no parameter 'stiffness'" "$LOG/name.err" || lb_fail "unknown name: rc $rc"
echo "PASS: replay in physics"
