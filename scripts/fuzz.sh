#!/usr/bin/env bash
# Builds the fuzz targets (fuzz/README.md) with clang, libFuzzer, AddressSanitizer and
# UndefinedBehaviorSanitizer into build-asan-ubsan/ (CMake preset `asan-ubsan`), then runs each for SECONDS
# on its corpus in build-asan-ubsan/corpus/<target>/ (kept between runs, seeded from the shipped files
# and fuzz/seeds/). Prints each target's execs, rate, coverage and corpus, also kept in
# build-asan-ubsan/fuzz-summary.txt. Fails on the first crash, leak, timeout or broken property: the
# input is left in build-asan-ubsan/crashes/<target>/; make it a regression input in
# fuzz/regressions/<target>/ once it is fixed.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (SECONDS: 60; TARGET: all; FUZZ_JOBS: 1)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(model_file train_config npy csv plan_request execute_plan_request)
case $seconds in '' | *[!0-9]*) echo "fuzz.sh: SECONDS = '$seconds' is not a whole number" >&2; exit 2 ;; esac

cmake --preset asan-ubsan > /dev/null
cmake --build --preset asan-ubsan --target glean-fuzzers

out=build-asan-ubsan
summary=$out/fuzz-summary.txt
: > "$summary.tmp"
printf '%-22s %12s %10s %8s %8s %8s %9s\n' target execs "execs/s" cov ft corpus seconds |
  tee -a "$summary.tmp"
failed=0
for t in "${targets[@]}"; do
  binary=$out/bin/glean-fuzz-$t
  [ -x "$binary" ] || { echo "fuzz.sh: no fuzz target '$t' ($binary)" >&2; exit 2; }
  mkdir -p "$out/corpus/$t" "$out/crashes/$t"
  dict=()
  [ -f "fuzz/dicts/$t.dict" ] && dict=(-dict="fuzz/dicts/$t.dict")
  log=$out/fuzz-$t.log
  status=0
  # The corpus first (new inputs go there), the seeds second (read only). A single input
  # taking over 25 s is a hang.
  "$binary" "$out/corpus/$t" "$out/fuzz/seeds/$t" "${dict[@]}" -max_total_time="$seconds" \
    -timeout=25 -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$out/crashes/$t/" \
    > "$log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+' "$log" | tail -1 || true)
  read -r _ c _ f _ corp <<< "${cov:-cov: - ft: - corp: -}"
  printf '%-22s %12s %10s %8s %8s %8s %9s\n' "$t" "${execs:--}" "${rate:--}" "$c" "$f" \
    "${corp%%/*}" "$seconds" | tee -a "$summary.tmp"
  if [ "$status" -ne 0 ]; then
    echo "fuzz.sh: $t failed (exit $status); its log is $log, the input in $out/crashes/$t/:" >&2
    grep -E 'ERROR|SUMMARY|property broken|Test unit written' "$log" | head -20 >&2 || true
    failed=1
  fi
done
mv "$summary.tmp" "$summary"
exit $failed
