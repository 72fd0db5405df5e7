#!/usr/bin/env bash
# Regenerate the checked-in seed corpora test/fuzz/corpus/<target>/ from the
# fuzzers' seed mode (test/fuzz/fuzz_util.h): deterministic bytes, so a
# format change shows up as a diff. Usage: scripts/make-fuzz-corpus.sh FUZZ_BUILD_DIR
set -euo pipefail
[[ $# -eq 1 ]] || { echo "usage: $0 FUZZ_BUILD_DIR" >&2; exit 2; }
cd "$(dirname "$0")/.."
for bin in "$1"/test/fuzz_*; do
  [[ -x $bin && -f test/fuzz/$(basename "$bin").c ]] || continue
  t=$(basename "$bin")
  rm -rf "test/fuzz/corpus/$t"
  mkdir -p "test/fuzz/corpus/$t"
  RSP_FUZZ_WRITE_SEEDS="test/fuzz/corpus/$t" "$bin" >/dev/null
  echo "make-fuzz-corpus: $t: $(ls "test/fuzz/corpus/$t" | wc -l) files, $(du -sk "test/fuzz/corpus/$t" | cut -f1) KiB"
done
