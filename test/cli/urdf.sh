#!/usr/bin/env bash
# rsp-model: the URDF parses with check_urdf (liburdfdom-tools) with a
# massless base_link root, has 38 links and 37 joints (28 revolute + 9 fixed),
# masses summing to the model's, collision and visual geometry on the chassis,
# the links and the soles, its chain reproduces docs/model.md's FK test
# vectors (so joint origins, rpy and axes are right) and puts each sole frame
# at the sole centre J7 + d_f x7 with z out of the sole; `info --json` is
# valid JSON with the expected total mass, and usage errors exit 2.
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
grep -q "root Link: base_link" "$TMP/check.txt" || fail "the root is not base_link"

links=$(grep -c '<link ' "$TMP/tmp.urdf")
joints=$(grep -c '<joint ' "$TMP/tmp.urdf")
revolute=$(grep -c 'type="revolute"' "$TMP/tmp.urdf")
fixed=$(grep -c 'type="fixed"' "$TMP/tmp.urdf")
[ "$links" -eq 38 ] || fail "expected 38 links, got $links"
[ "$joints" -eq 37 ] || fail "expected 37 joints, got $joints"
[ "$revolute" -eq 28 ] || fail "expected 28 revolute joints, got $revolute"
[ "$fixed" -eq 9 ] || fail "expected 9 fixed joints, got $fixed"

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
links = {l.get("name"): l for l in root.findall("link")}
assert links["base_link"].find("inertial") is None, "base_link carries mass"
total = sum(float(l.find("inertial/mass").get("value")) for l in links.values() if l.find("inertial") is not None)
assert abs(total - 121.25) < 0.01, ("URDF mass", total)
for name in ["chassis"] + ["%s_link%d" % (l, k) for l in ("FR", "FL", "RR", "RL") for k in (2, 4, 6, 7)] \
        + ["%s_sole" % l for l in ("FR", "FL", "RR", "RL")]:
    assert links[name].find("collision") is not None and links[name].find("visual") is not None, name

def step(R, p, j, q):
    o = j.find("origin")
    xyz = [float(v) for v in o.get("xyz").split()]
    r, pi_, y = [float(v) for v in o.get("rpy").split()]
    t = vec(R, xyz); p = [p[i] + t[i] for i in range(3)]
    R = mul(R, mul(rz(y), mul(ry(pi_), rx(r))))
    if j.find("axis") is not None:
        R = mul(R, axis_angle([float(v) for v in j.find("axis").get("xyz").split()], q))
    return R, p

def fk(limb, q, sole=False):
    R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]; p = [0.0, 0.0, 0.0]
    for k in range(7):
        R, p = step(R, p, joints["%s_j%d" % (limb, k + 1)], q[k])
    if sole:
        x7 = [R[i][0] for i in range(3)]
        Rs, ps = step(R, p, joints["%s_sole_fixed" % limb], 0)
        want = [p[i] + 0.15 * x7[i] for i in range(3)]
        assert max(abs(ps[i] - want[i]) for i in range(3)) < 1e-12, (limb, "sole", ps, want)
        assert max(abs(Rs[i][2] + x7[i]) for i in range(3)) < 1e-12, (limb, "sole z", Rs)
    return p

d = math.pi / 180
cases = [([0] * 7, (0.38410, -0.54844, -0.97403)),
         ([15*d, 90*d, -30*d, -90*d, 90*d, -30*d, 90*d], (0.46276, -0.57098, -0.59065))]
bad = 0
for q, ref in cases:
    for limb, sx, sy, sq in (("FR", 1, 1, 1), ("FL", 1, -1, -1), ("RR", -1, 1, -1), ("RL", -1, -1, 1)):
        p = fk(limb, [sq * v for v in q], sole=True)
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
