#!/usr/bin/env bash
# rspd's options without any network: --help, unknown flags, values out of
# range, a config file (good keys accepted, bad ones named with their line),
# flags overriding the file; start-up refused (exit 1, file named) when the
# table directory is missing. Every case ends before rspd creates its LCM.
# Usage: rspd_args.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
RSPD="$1/daemon/rspd"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
expect() { # code words... -- args
  local code=$1 word=$2
  shift 2
  set +e
  "$RSPD" "$@" > "$TMP/out" 2> "$TMP/err"
  local rc=$?
  set -e
  [ "$rc" = "$code" ] || fail "rspd $* exited $rc, expected $code: $(cat "$TMP/err")"
  [ -z "$word" ] || grep -q -- "$word" "$TMP/err" "$TMP/out" || fail "rspd $*: no '$word' in: $(cat "$TMP/err")"
}
expect 0 "usage" --help
expect 2 "unknown option" --bogus 1
expect 2 "expects a value" --rate
expect 2 "\[10, 2000\]" --rate 5
expect 2 "\[10, 2000\]" --rate nan
expect 2 "watchdog-ms" --watchdog-ms 0
expect 2 "polish-budget" --polish-budget -1
expect 2 "snapshot-size" --snapshot-size 10x10
expect 2 "unexpected argument" stray
expect 2 "amax" --amax 0
expect 2 "amax" --amax nan
expect 2 "amax" --amax 1e6
expect 2 "rt-cpu" --rt-cpu bogus
expect 2 "rt-cpu" --rt-cpu 1024
expect 2 "rt-cpu" --rt-cpu -3
printf 'rate = 250\n# a comment\nwatchdog-ms = 800  # trailing\n' > "$TMP/good.conf"
printf 'rate = 250\nfrobnicate = 3\n' > "$TMP/bad.conf"
printf 'rate 250\n' > "$TMP/syntax.conf"
expect 2 "bad.conf line 2" --config "$TMP/bad.conf"
expect 2 "key = value" --config "$TMP/syntax.conf"
expect 2 "cannot read the config file" --config "$TMP/none.conf"
# a good file, then the tables are checked (and refused: no such directory)
expect 1 "nowhere" --config "$TMP/good.conf" --tables "$TMP/nowhere" --log-dir "$TMP/log"
# a flag after the file wins: a bad rate on the command line is still refused
expect 2 "\[10, 2000\]" --config "$TMP/good.conf" --rate 99999
echo "PASS: rspd options"
