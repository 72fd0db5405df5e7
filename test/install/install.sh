#!/usr/bin/env bash
# rsp as a lab installs it: `cmake --install` into a fresh prefix, then a
# project outside rsp (test/install/CMakeLists.txt) built with find_package(rsp)
# against the static and the shared rsp_core, the same program through
# pkg-config, the Python LCM types imported, and an installed tool run from
# another directory, finding its tables through RSP_TABLES and reporting
# --version with the model hash.
# Usage: install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$(cd "$1" && pwd)
SRC=$(cd "$2" && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
P="$TMP/prefix"
cmake --install "$BUILD" --prefix "$P" > "$TMP/install.log" || fail "cmake --install failed: $(tail -3 "$TMP/install.log")"
for f in bin/rspd bin/rspd-plan bin/rspd-render bin/rsp-zmp bin/rsp-precompute include/rsp/rsp_model.h include/rsp_lcmtypes/rsp_gait_request_t.h \
         lib/librsp_core.a lib/librsp_core.so lib/cmake/rsp/rspConfig.cmake lib/pkgconfig/rsp.pc \
         lib/systemd/system/rspd.service share/doc/rsp/README.md share/doc/rsp/examples/rspd.conf.example \
         share/rsp/lcmtypes/gait_request_t.lcm lib/python3/dist-packages/rsp/__init__.py; do
  [ -e "$P/$f" ] || fail "not installed: $f"
done
grep -q "ExecStart=$P/bin/rspd --config" "$P/lib/systemd/system/rspd.service" || fail "the unit does not start the installed rspd"

# find_package(rsp), static and shared
cmake -S "$SRC/test/install" -B "$TMP/consumer" -DCMAKE_PREFIX_PATH="$P" -DCMAKE_BUILD_TYPE=Release \
    > "$TMP/configure.log" 2>&1 || fail "configure against the installed rsp failed: $(tail -5 "$TMP/configure.log")"
cmake --build "$TMP/consumer" > "$TMP/build.log" 2>&1 || fail "build against the installed rsp failed: $(tail -5 "$TMP/build.log")"
a=$("$TMP/consumer/consumer_static") || fail "consumer_static failed"
b=$(LD_LIBRARY_PATH="$P/lib" "$TMP/consumer/consumer_shared") || fail "consumer_shared failed"
[ "$a" = "$b" ] || fail "static and shared differ: '$a' / '$b'"
grep -q "mass 121.25 kg, FR J7 0.600 -0.500 -0.600, lcm ok" <<< "$a" || fail "unexpected: $a"
# (ldd's output taken whole: `ldd | grep -q` under pipefail fails when grep exits first)
deps=$(LD_LIBRARY_PATH="$P/lib" ldd "$TMP/consumer/consumer_shared")
grep -q "$P/lib/librsp_core.so" <<< "$deps" || fail "consumer_shared does not use the installed librsp_core.so"

# pkg-config
PKG_CONFIG_PATH="$P/lib/pkgconfig" pkg-config --exists rsp || fail "pkg-config does not find rsp"
# shellcheck disable=SC2046
cc -o "$TMP/pc" "$SRC/test/install/consumer.c" -I"$P/include/rsp_lcmtypes" \
    $(PKG_CONFIG_PATH="$P/lib/pkgconfig" pkg-config --cflags --libs --static rsp) "$P/lib/librsp_lcmtypes.a" \
    $(pkg-config --libs lcm) || fail "the pkg-config build failed"
[ "$(LD_LIBRARY_PATH="$P/lib" "$TMP/pc")" = "$a" ] || fail "the pkg-config build prints something else"

# the Python LCM types
PYTHONPATH="$P/lib/python3/dist-packages" python3 -c "
import rsp
m = rsp.gait_request_t(); m.request_id = 7; m.vmax = 1.0
assert rsp.gait_request_t.decode(m.encode()).request_id == 7" || fail "the Python LCM types do not round-trip"

# an installed tool from another directory: --version, and tables through RSP_TABLES
cd "$TMP"
v=$("$P/bin/rsp-zmp" --version) || fail "rsp-zmp --version failed"
grep -q "^rsp-zmp $(sed -n 's/^project(rsp VERSION \([0-9.]*\).*/\1/p' "$SRC/CMakeLists.txt") (model [0-9a-f]\{64\})$" \
  <<< "$v" || fail "rsp-zmp --version: '$v'"
mkdir -p "$TMP/tables"
"$P/bin/rsp-precompute" ik --family 6 --out "$TMP/tables/ik_family6.rspt" --x 0.28:0.84:0.04 --y -0.62:-0.34:0.035 \
    --z -0.725:-0.5:0.025 --quiet || fail "installed rsp-precompute failed"
RSP_TABLES="$TMP/tables" "$P/bin/rsp-zmp" --vmax 1.5 --timing sqrt --step-length 0.1 --json > "$TMP/z.json" \
  || fail "installed rsp-zmp with RSP_TABLES failed"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['feasible'], j" "$TMP/z.json" || fail "plan not feasible"
set +e
"$P/bin/rsp-zmp" --vmax 1.5 --timing sqrt --step-length 0.1 > /dev/null 2> "$TMP/err"
rc=$?
set -e
[ "$rc" = 1 ] && grep -q "$P/share/rsp/tables" "$TMP/err" || fail "without RSP_TABLES the installed data dir is not the one looked in: $(cat "$TMP/err")"
echo "install.sh: OK ($a)"
