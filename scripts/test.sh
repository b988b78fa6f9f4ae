#!/usr/bin/env bash
# Sets up the machine, builds, and runs every test: the Release build, then the same suite under
# AddressSanitizer and UndefinedBehaviorSanitizer with a short fuzz run, and the threaded tests
# under ThreadSanitizer (scripts/sanitize.sh). --no-sanitizers stops after the Release tests.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitizers=1
for arg in "$@"; do
  case $arg in
    --no-sanitizers) sanitizers=0 ;;
    *) echo "test.sh: unknown argument '$arg' (--no-sanitizers)" >&2; exit 2 ;;
  esac
done
bash scripts/setup.sh
bash scripts/check_format.sh
bash scripts/check_includes.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j 2
if [ "$sanitizers" -eq 1 ]; then
  bash scripts/sanitize.sh
fi
