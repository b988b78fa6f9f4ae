#!/usr/bin/env bash
# Sets up the machine, builds, and runs every test: the Release build and clang-tidy over its
# sources, then the same suite under AddressSanitizer and UndefinedBehaviorSanitizer with a short
# fuzz run, and the threaded tests under ThreadSanitizer (scripts/sanitize.sh). --no-sanitizers
# stops after the Release tests and clang-tidy.
# Ends with the time each phase took.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitizers=1
for arg in "$@"; do
  case $arg in
    --no-sanitizers) sanitizers=0 ;;
    *) echo "test.sh: unknown argument '$arg' (--no-sanitizers)" >&2; exit 2 ;;
  esac
done
timings=()
# phase NAME COMMAND...: runs the command and records how long it took.
phase() {
  local name=$1 start
  shift
  start=$(date +%s)
  "$@"
  timings+=("$name $(( $(date +%s) - start )) s")
}
phase setup bash scripts/setup.sh
phase checks bash -c 'bash scripts/check_format.sh && bash scripts/check_includes.sh'
phase release-build bash scripts/build.sh
phase release-tests ctest --test-dir build --output-on-failure -j 2
phase tidy bash scripts/tidy.sh
if [ "$sanitizers" -eq 1 ]; then
  phase asan-ubsan bash scripts/sanitize.sh asan-ubsan
  phase tsan bash scripts/sanitize.sh tsan
fi
for t in "${timings[@]}"; do echo "test.sh: $t"; done
