#!/usr/bin/env bash
# Loopback: the two-at-a-time gait, 5 cycles at 1.3 rad/s and 10 rad/s^2
# (the planner searches the fastest shape at those limits): no violation
# (joint speed, limits, stance slip, true ZMP inside the support), the
# measured speed (median cycle) within 2 % of the predicted one, the status
# carrying the acceleration limit and the limit use. Then an auto request at
# the same limits picks the two-at-a-time gait from the cached search
# without searching again, and the fake robot still sees no violation. A
# request at 1.62 rad/s and the default 20 rad/s^2 takes its shape from the
# shape table (its 1.5 rad/s point) without a search, and walks as planned.
# Both start moving before their whole plan is built, from exactly its start.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
lb_daemon
lb_robot
"$SEND" --gait two-at-a-time --cycles 5 --vmax 1.3 --amax 10 --snapshots start --wait-ready 30 --timeout 200 \
  --json > "$LOG/send.out" 2> "$LOG/send.err" || lb_fail "rsp-send two-at-a-time exited $?"
grep -q '"state": "DONE"' "$LOG/send.out" || lb_fail "no DONE status"
grep -q '"reason": "planned; two-at-a-time shape searched' "$LOG/send.out" || lb_fail "no shape search reported"
lb_check_status "$LOG/send.out" two-at-a-time 10 1.3 4
lb_stop_robot
lb_check_robot 5000 0.02
ls "$LOG"/snap_*.png > /dev/null 2>&1 || lb_fail "no snapshot at plan start"
lb_robot
"$SEND" --gait auto --cycles 1 --vmax 1.3 --amax 10 --no-polish --wait-ready 30 --timeout 200 --json \
  > "$LOG/auto.out" 2> "$LOG/auto.err" || lb_fail "rsp-send auto exited $?"
grep -q '"reason": "auto: crawl .*two-at-a-time shape cached' "$LOG/auto.out" \
  || lb_fail "auto did not take the cached shape: $(grep -m1 auto: "$LOG/auto.out")"
lb_check_status "$LOG/auto.out" two-at-a-time 10 1.3 4
n=$(grep -c '"event": "shape_search"' "$LOG/requests.jsonl")
[ "$n" = 1 ] || lb_fail "$n shape searches logged, expected 1 (the repeat is cached)"
lb_stop_robot
lb_check_robot 500
lb_robot
"$SEND" --gait two-at-a-time --cycles 5 --vmax 1.62 --wait-ready 30 --timeout 200 --json \
  > "$LOG/table.out" 2> "$LOG/table.err" || lb_fail "rsp-send at 1.62 rad/s exited $?"
grep -q '"reason": "planned; two-at-a-time shape from the shape table' "$LOG/table.out" \
  || lb_fail "the shape did not come from the table: $(grep -m1 planned "$LOG/table.out")"
grep -q '"event": "shape_table".*"used": true, "grid_vmax": 1.5, "grid_amax": 20' "$LOG/requests.jsonl" \
  || lb_fail "no shape_table event at the 1.5 rad/s grid point"
n=$(grep -c '"event": "shape_search"' "$LOG/requests.jsonl")
[ "$n" = 1 ] || lb_fail "$n shape searches logged, expected still 1 (the table answers)"
lb_check_status "$LOG/table.out" two-at-a-time 20 1.62 4
# both two-at-a-time requests moved to their start from a one-cycle plan
# while the whole plan was built, and the whole plan starts exactly there
# (auto chooses its gait at the end: not staged)
python3 - "$LOG/requests.jsonl" <<'PY' || lb_fail "the staged start"
import json, sys
staged = [json.loads(l) for l in open(sys.argv[1]) if '"staged_plan"' in l]
assert len(staged) == 2 and all(e["start_gap"] == 0 for e in staged), staged
PY
lb_stop_robot
lb_check_robot 3000 0.02
echo "PASS: two-at-a-time loopback"
