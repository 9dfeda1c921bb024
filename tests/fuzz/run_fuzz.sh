#!/usr/bin/env bash
# Runs one libFuzzer target on a fresh copy of its seed corpus, inside WORK (the grown corpus
# in WORK/corpus, any crash, leak or timeout input in WORK/ as crash-*, leak-*, timeout-*).
# Exits non-zero, naming the input, when the target finds one.
# Usage: tests/fuzz/run_fuzz.sh FUZZER SEED_DIR WORK [libFuzzer flags...]
set -euo pipefail
fuzzer=$1 seeds=$2 work=$3
shift 3
[[ -d "$seeds" ]] || { echo "run_fuzz: no seed corpus $seeds (run the fuzz_seeds test)" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work/corpus"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# -timeout: an input taking over 10 s is a hang; -rss_limit_mb: over 2 GiB is a finding too.
if ! "$fuzzer" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work/" \
    "$@" "$work/corpus" "$seeds"; then
  echo "run_fuzz: $(basename "$fuzzer") found an input: $(ls "$work"/crash-* "$work"/leak-* \
    "$work"/timeout-* "$work"/oom-* 2>/dev/null | tr '\n' ' ')" >&2
  exit 1
fi
echo "run_fuzz: corpus $(ls "$work/corpus" | wc -l) inputs"
