#!/usr/bin/env bash
# Run one libFuzzer target of test/fuzz/ for a time or a number of executions,
# from its checked-in corpus (test/fuzz/corpus/<target>/) plus the seeds the
# binary writes itself (seed mode, test/fuzz/fuzz_util.h), and print its
# executions and executions per second.
# Usage: scripts/run-fuzz.sh --seconds S | --runs N  FUZZER_BINARY CORPUS_DIR
# Exits non-zero if the fuzzer reports a crash, leak, timeout or failed
# invariant; the work directory (corpus, artifacts, log) is then kept and
# the artifact's path printed (reproduce: FUZZER_BINARY ARTIFACT).
set -euo pipefail
usage() { echo "usage: $0 --seconds S | --runs N  FUZZER_BINARY CORPUS_DIR" >&2; exit 2; }
[[ $# -eq 4 ]] || usage
case $1 in
  --seconds) limit=(-max_total_time="$2"); what="$2 s" ;;
  --runs) limit=(-runs="$2"); what="$2 runs" ;;
  *) usage ;;
esac
[[ $2 =~ ^[0-9]+$ ]] || usage
fuzzer=$3
corpus_in=$4
name=$(basename "$fuzzer")
[[ -x "$fuzzer" ]] || { echo "run-fuzz: $fuzzer is not executable" >&2; exit 2; }
[[ -d "$corpus_in" ]] || { echo "run-fuzz: no corpus directory $corpus_in" >&2; exit 2; }
work=$(mktemp -d "/tmp/rsp_${name}_XXXXXX")
mkdir "$work/corpus" "$work/seeds" "$work/artifacts"
cp "$corpus_in"/* "$work/corpus/" 2>/dev/null || true
# Fresh seeds too, so a checked-in corpus behind a format change still seeds
# the run with valid inputs.
RSP_FUZZ_WRITE_SEEDS="$work/seeds" "$fuzzer" >"$work/seed.log" 2>&1 \
  || { cat "$work/seed.log" >&2; echo "run-fuzz: $name: seeding failed" >&2; exit 1; }
compgen -G "$work/seeds/*" >/dev/null || { echo "run-fuzz: $name wrote no seeds" >&2; exit 1; }

start=$(date +%s.%N)
status=0
"$fuzzer" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" "$work/corpus" "$work/seeds" >"$work/fuzz.log" 2>&1 || status=$?
end=$(date +%s.%N)
if [[ $status -ne 0 ]] || compgen -G "$work/artifacts/*" >/dev/null; then
  tail -n 40 "$work/fuzz.log"
  echo "run-fuzz: $name FAILED (exit $status); log, corpus and artifacts in $work" >&2
  for a in "$work"/artifacts/*; do [[ -e $a ]] && echo "run-fuzz: reproduce with: $fuzzer $a" >&2; done
  exit 1
fi
stat() { grep -o "stat::$1: *[0-9]*" "$work/fuzz.log" | grep -o '[0-9]*$' || echo '?'; }
runs=$(stat number_of_executed_units)
secs=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')
rate=$(awk -v n="$runs" -v s="$secs" 'BEGIN { if (s > 0 && n ~ /^[0-9]+$/) printf "%.0f", n / s; else print "?" }')
cov=$(grep -o 'cov: [0-9]*' "$work/fuzz.log" | tail -1 | grep -o '[0-9]*' || echo '?')
echo "run-fuzz: $name OK ($what): $runs executions in $secs s, $rate exec/s, coverage $cov, corpus $(ls "$work/corpus" | wc -l) files"
rm -rf "$work"
