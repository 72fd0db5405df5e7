#!/usr/bin/env bash
# rsp-model: the URDF parses with check_urdf (liburdfdom-tools), has 33 links
# and 32 joints (28 revolute + 4 fixed), its chain reproduces docs/model.md's
# FK test vectors (so joint origins, rpy and axes are right), `info --json`
# is valid JSON with the expected total mass, and usage errors exit 2.
# Usage: urdf.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
TOOL="$BUILD/tools/rsp-model"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$TOOL" urdf > "$TMP/tmp.urdf" || fail "rsp-model urdf failed"
check_urdf "$TMP/tmp.urdf" > "$TMP/check.txt" || { cat "$TMP/check.txt"; fail "check_urdf rejected the URDF"; }
grep -q "robot name is: robosimian_rsp" "$TMP/check.txt" || fail "robot name"

links=$(grep -c '<link ' "$TMP/tmp.urdf")
joints=$(grep -c '<joint ' "$TMP/tmp.urdf")
revolute=$(grep -c 'type="revolute"' "$TMP/tmp.urdf")
fixed=$(grep -c 'type="fixed"' "$TMP/tmp.urdf")
[ "$links" -eq 33 ] || fail "expected 33 links, got $links"
[ "$joints" -eq 32 ] || fail "expected 32 joints, got $joints"
[ "$revolute" -eq 28 ] || fail "expected 28 revolute joints, got $revolute"
[ "$fixed" -eq 4 ] || fail "expected 4 fixed joints, got $fixed"

# Independent FK through the URDF's own joint tree (pure Python, no numpy):
# docs/model.md sec. 2 vectors, mirrored to every limb by the sec. 1 rule.
python3 - "$TMP/tmp.urdf" <<'PY' || fail "URDF FK does not match docs/model.md"
import math, sys
import xml.etree.ElementTree as ET

def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
def vec(A, v):
    return [sum(A[i][k] * v[k] for k in range(3)) for i in range(3)]
def rx(a):
    c, s = math.cos(a), math.sin(a); return [[1, 0, 0], [0, c, -s], [0, s, c]]
def ry(a):
    c, s = math.cos(a), math.sin(a); return [[c, 0, s], [0, 1, 0], [-s, 0, c]]
def rz(a):
    c, s = math.cos(a), math.sin(a); return [[c, -s, 0], [s, c, 0], [0, 0, 1]]
def axis_angle(ax, q):
    x, y, z = ax; c, s = math.cos(q), math.sin(q); C = 1 - c
    return [[c + x*x*C, x*y*C - z*s, x*z*C + y*s],
            [y*x*C + z*s, c + y*y*C, y*z*C - x*s],
            [z*x*C - y*s, z*y*C + x*s, c + z*z*C]]

root = ET.parse(sys.argv[1]).getroot()
joints = {j.get("name"): j for j in root.findall("joint")}
def fk(limb, q):
    R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]; p = [0.0, 0.0, 0.0]
    for k in range(7):
        j = joints["%s_j%d" % (limb, k + 1)]
        o = j.find("origin")
        xyz = [float(v) for v in o.get("xyz").split()]
        r, pi_, y = [float(v) for v in o.get("rpy").split()]
        ax = [float(v) for v in j.find("axis").get("xyz").split()]
        t = vec(R, xyz); p = [p[i] + t[i] for i in range(3)]
        R = mul(mul(R, mul(rz(y), mul(ry(pi_), rx(r)))), axis_angle(ax, q[k]))
    return p

d = math.pi / 180
cases = [([0] * 7, (0.38410, -0.54844, -0.97403)),
         ([15*d, 90*d, -30*d, -90*d, 90*d, -30*d, 90*d], (0.46276, -0.57098, -0.59065))]
bad = 0
for q, ref in cases:
    for limb, sx, sy, sq in (("FR", 1, 1, 1), ("FL", 1, -1, -1), ("RR", -1, 1, -1), ("RL", -1, -1, 1)):
        p = fk(limb, [sq * v for v in q])
        want = (sx * ref[0], sy * ref[1], ref[2])
        err = max(abs(p[i] - want[i]) for i in range(3))
        if err > 1e-5:
            print("%s q=%s: J7 %s, want %s" % (limb, q, p, want)); bad += 1
sys.exit(1 if bad else 0)
PY

"$TOOL" info --json > "$TMP/info.json" || fail "rsp-model info --json failed"
python3 -c 'import json,sys; json.load(sys.stdin)' < "$TMP/info.json" || fail "info --json is not JSON"
# Chassis 46.658335 + 4 x 18.647909 (the sled is deliberately left out).
python3 - "$TMP/info.json" <<'PY' || fail "info --json values"
import json, sys
j = json.load(open(sys.argv[1]))
assert abs(j["total_mass"] - 121.25) < 0.01, j["total_mass"]
assert j["num_bodies"] == 33 and j["num_point_masses"] == 198
assert len(j["bodies"]) == 33 and len(j["joint_limits"]) == 7
PY
"$TOOL" info > /dev/null || fail "rsp-model info failed"
"$TOOL" --help | grep -q usage || fail "--help"

set +e
"$TOOL" bogus > /dev/null 2> "$TMP/err.txt"; rc=$?
"$TOOL" info --bogus > /dev/null 2>&1; rc2=$?
"$TOOL" > /dev/null 2>&1; rc3=$?
set -e
[ "$rc" -eq 2 ] || fail "rsp-model bogus exited $rc, want 2"
[ -s "$TMP/err.txt" ] || fail "rsp-model bogus printed nothing on stderr"
[ "$rc2" -eq 2 ] || fail "rsp-model info --bogus exited $rc2, want 2"
[ "$rc3" -eq 2 ] || fail "rsp-model without a subcommand exited $rc3, want 2"
echo "urdf.sh: ok"
