#!/usr/bin/env bash
# Builds the fuzz targets (fuzz/README.md) with clang, libFuzzer, AddressSanitizer and
# UndefinedBehaviorSanitizer into build-asan-ubsan/ (CMake preset `asan-ubsan`), then runs each for SECONDS
# on its corpus in build-asan-ubsan/corpus/<target>/ (kept between runs, seeded from the shipped files
# and fuzz/seeds/). Prints each target's execs, rate, coverage and corpus, also kept in
# build-asan-ubsan/fuzz-summary.txt. Fails on any crash, leak, timeout or broken property: the
# input is left in build-asan-ubsan/crashes/<target>/; make it a regression input in
# fuzz/regressions/<target>/ once it is fixed.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (SECONDS: 60; TARGET: all;
#        FUZZ_JOBS: how many fuzz at once, default one per core)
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
jobs=${FUZZ_JOBS:-$(nproc)}
case $jobs in '' | *[!0-9]* | 0) echo "fuzz.sh: FUZZ_JOBS = '$jobs' is not a positive whole number" >&2; exit 2 ;; esac
for t in "${targets[@]}"; do
  [ -x "$out/bin/glean-fuzz-$t" ] || { echo "fuzz.sh: no fuzz target '$t' ($out/bin/glean-fuzz-$t)" >&2; exit 2; }
done

# fuzz_one TARGET: fuzzes it for SECONDS; writes its summary row to $out/fuzz-TARGET.row and
# returns the fuzzer's exit status.
fuzz_one() {
  local t=$1 binary=$out/bin/glean-fuzz-$1 log=$out/fuzz-$1.log status=0
  mkdir -p "$out/corpus/$t" "$out/crashes/$t"
  local dict=()
  [ -f "fuzz/dicts/$t.dict" ] && dict=(-dict="fuzz/dicts/$t.dict")
  # The corpus first (new inputs go there), the seeds second (read only). A single input
  # taking over 25 s is a hang.
  "$binary" "$out/corpus/$t" "$out/fuzz/seeds/$t" "${dict[@]}" -max_total_time="$seconds" \
    -timeout=25 -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$out/crashes/$t/" \
    > "$log" 2>&1 || status=$?
  local execs rate cov c f corp
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+' "$log" | tail -1 || true)
  read -r _ c _ f _ corp <<< "${cov:-cov: - ft: - corp: -}"
  printf '%-22s %12s %10s %8s %8s %8s %9s\n' "$t" "${execs:--}" "${rate:--}" "$c" "$f" \
    "${corp%%/*}" "$seconds" > "$out/fuzz-$t.row"
  return "$status"
}

# Each fuzzer runs on one core: FUZZ_JOBS of them at a time (default: one per core).
pids=()
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  fuzz_one "$t" &
  pids+=($!)
done
printf '%-22s %12s %10s %8s %8s %8s %9s\n' target execs "execs/s" cov ft corpus seconds > "$summary.tmp"
failed=0
for i in "${!targets[@]}"; do
  t=${targets[$i]}
  status=0
  wait "${pids[$i]}" || status=$?
  cat "$out/fuzz-$t.row" >> "$summary.tmp"
  if [ "$status" -ne 0 ]; then
    echo "fuzz.sh: $t failed (exit $status); its log is $out/fuzz-$t.log, the input in $out/crashes/$t/:" >&2
    grep -E 'ERROR|SUMMARY|property broken|Test unit written' "$out/fuzz-$t.log" | head -20 >&2 || true
    failed=1
  fi
done
cat "$summary.tmp"
mv "$summary.tmp" "$summary"
exit $failed
