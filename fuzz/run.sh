#!/usr/bin/env bash
# Runs one libFuzzer target: run.sh FUZZER NAME SECONDS WORKDIR [libFuzzer options...]
# First every seed in tests/data/fuzz/<name>/ and every known crasher in
# tests/data/fuzz/crashes/<name>/ must pass, then it fuzzes for SECONDS. New inputs go to
# WORKDIR/corpus/<name>/ (the seeds stay untouched), a failing input to WORKDIR/crashes/<name>-*.
# Non-zero exit on any crash, sanitizer report, undocumented exception, leak, timeout or OOM.
set -eu
fuzzer=$1 name=$2 seconds=$3 work=$4
shift 4
here=$(cd "$(dirname "$0")" && pwd)
seeds=$here/../tests/data/fuzz/$name
crashes=$here/../tests/data/fuzz/crashes/$name
mkdir -p "$work/corpus/$name" "$work/crashes" "$work/tmp"
export TMPDIR=$work/tmp  # the inputs written as files (fuzz_support.hpp)
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:fast_unwind_on_malloc=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/lsan.supp}
dict=()
if [ -f "$here/$name.dict" ]; then dict=(-dict="$here/$name.dict"); fi
limits=(-timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024)
if [ -d "$crashes" ] && [ -n "$(ls -A "$crashes")" ]; then
  echo "fuzz $name: known crashers in $crashes"
  "$fuzzer" "${limits[@]}" "$crashes"/*
fi
echo "fuzz $name: $seconds s from the seeds in $seeds"
"$fuzzer" "${dict[@]}" "${limits[@]}" -max_total_time="$seconds" -print_final_stats=1 \
  -artifact_prefix="$work/crashes/$name-" "$@" "$work/corpus/$name" "$seeds"
