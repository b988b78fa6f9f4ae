#!/usr/bin/env bash
# The Release suite RUNS times in a row (default 3) while stress-ng keeps both cores busy, as a
# shared CI machine may: the tests wait on events, so they must pass however slow the machine
# is. Needs a built tree (scripts/build.sh). Prints each run's result and time; fails on the
# first failing run, leaving its log in build/test_under_load/run-N.log.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-3}
command -v stress-ng > /dev/null || bash scripts/setup.sh
out=build/test_under_load
mkdir -p "$out"
stress-ng --cpu 2 --timeout 0 --quiet &
stress_pid=$!
trap 'kill $stress_pid 2>/dev/null; wait $stress_pid 2>/dev/null || true' EXIT
for run in $(seq "$runs"); do
  start=$(date +%s)
  if ! ctest --test-dir build -j 2 --output-on-failure > "$out/run-$run.log" 2>&1; then
    grep -E "tests passed|Failed|\*\*\*" "$out/run-$run.log" | tail -20
    echo "test_under_load: run $run of $runs failed ($out/run-$run.log)"
    exit 1
  fi
  echo "test_under_load: run $run of $runs passed in $(( $(date +%s) - start )) s: $(grep 'tests passed' "$out/run-$run.log")"
done
