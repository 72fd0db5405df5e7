#!/usr/bin/env bash
# Fuzz the table loader for a fixed time from a generated seed corpus.
# Usage: scripts/run-fuzz.sh FUZZER_BINARY SECONDS
# Exits non-zero if the fuzzer reports a crash/leak/timeout; the work
# directory (corpus, crash artifacts, log) is then kept for inspection.
set -euo pipefail
if [[ $# -ne 2 ]]; then
  echo "usage: $0 FUZZER_BINARY SECONDS" >&2
  exit 2
fi
fuzzer=$1
secs=$2
[[ -x "$fuzzer" ]] || { echo "run-fuzz: $fuzzer is not executable" >&2; exit 2; }
work=$(mktemp -d /tmp/rsp_fuzz_XXXXXX)
mkdir "$work/corpus" "$work/artifacts"

# The fuzzer binary writes its own valid seed table (see fuzz_table_loader.c),
# so the seed always matches the current format. -runs=0: seed only.
RSP_FUZZ_WRITE_SEED="$work/corpus/seed.rspt" "$fuzzer" -runs=0 "$work/corpus" \
  >"$work/seed.log" 2>&1 || { cat "$work/seed.log" >&2; echo "run-fuzz: seeding failed" >&2; exit 1; }
[[ -s "$work/corpus/seed.rspt" ]] || { echo "run-fuzz: no seed written" >&2; exit 1; }

status=0
"$fuzzer" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" "$work/corpus" >"$work/fuzz.log" 2>&1 || status=$?
tail -n 25 "$work/fuzz.log"
if [[ $status -ne 0 ]] || compgen -G "$work/artifacts/*" >/dev/null; then
  echo "run-fuzz: FAILED (exit $status); log, corpus and artifacts in $work" >&2
  exit 1
fi
runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/fuzz.log" | grep -o '[0-9]*$' || true)
echo "run-fuzz: OK, ${runs:-?} executions in ${secs}s, corpus $(ls "$work/corpus" | wc -l) files"
rm -rf "$work"
