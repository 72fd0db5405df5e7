#!/usr/bin/env bash
# Loopback: rspd refuses to start on a missing table directory, a missing
# IK table, a corrupt table (one flipped payload byte), a truncated one and
# a corrupt shape table, naming the file and the reason, exit 1, without
# ever streaming.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
expect_refusal() { # dir word
  set +e
  "$RSPD" --tables "$1" --log-dir "$LOG" > "$LOG/r.out" 2> "$LOG/r.err"
  rc=$?
  set -e
  [ "$rc" = 1 ] || lb_fail "rspd on $1 exited $rc, expected 1"
  grep -q "refusing to start\|cannot be read" "$LOG/r.err" || lb_fail "no refusal message: $(cat "$LOG/r.err")"
  grep -q "$2" "$LOG/r.err" || lb_fail "the message does not name '$2': $(cat "$LOG/r.err")"
}
expect_refusal "$TMP/nowhere" "nowhere"
mkdir "$TMP/t1" && cp "$TABLES"/vi_family3_h060.* "$TMP/t1/"
expect_refusal "$TMP/t1" "ik_family6.rspt"
mkdir "$TMP/t2" && cp "$TABLES"/* "$TMP/t2/"
python3 - "$TMP/t2/ik_family6.rspt" << 'PY'
import sys
p = sys.argv[1]; b = bytearray(open(p, "rb").read()); b[len(b) // 2] ^= 0x5a; open(p, "wb").write(b)
PY
expect_refusal "$TMP/t2" "ik_family6.rspt"
grep -qi "checksum" "$LOG/r.err" || lb_fail "a flipped byte is not reported as a checksum mismatch"
mkdir "$TMP/t3" && cp "$TABLES"/* "$TMP/t3/"
truncate -s 1000 "$TMP/t3/vi_family3_h060.policy.rspt"
expect_refusal "$TMP/t3" "vi_family3_h060.policy.rspt"
mkdir "$TMP/t4" && cp "$TABLES"/* "$TMP/t4/"
python3 - "$TMP/t4/zmp_shapes_family6_h060.rspt" << 'PY'
import sys
p = sys.argv[1]; b = bytearray(open(p, "rb").read()); b[2048 + 9] ^= 0x5a; open(p, "wb").write(b)
PY
expect_refusal "$TMP/t4" "zmp_shapes_family6_h060.rspt"
echo "PASS: corrupt and missing tables refused"
