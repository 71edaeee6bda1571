#!/usr/bin/env bash
# Run one libFuzzer harness for a bounded time on a copy of its seed corpus (the committed corpus
# stays as it is). Usage: run_fuzzer.sh HARNESS CORPUS_DIR ARTIFACT_DIR SECONDS
# SECONDS 0 runs each seed once, without mutations.
# Exits non-zero on any crash, sanitizer report, leak, timeout (10 s per input) or out-of-memory
# (2 GiB); the offending input is kept in ARTIFACT_DIR.
set -euo pipefail
harness=$1 corpus=$2 artifacts=$3 seconds=$4
work=$(mktemp -d "${TMPDIR:-/tmp}/adf_fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/corpus" "$work/tmp"
cp -r "$corpus/." "$work/corpus/"
mkdir -p "$artifacts"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1:suppressions=$here/ubsan.supp}
limit=(-max_total_time="$seconds")
[ "$seconds" -gt 0 ] || limit=(-runs=0)
TMPDIR=$work/tmp "$harness" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts/$(basename "$harness")-" "$work/corpus"
