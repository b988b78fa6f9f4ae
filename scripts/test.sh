#!/usr/bin/env bash
# Sets up the machine, builds, and runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/check_format.sh
bash scripts/check_includes.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j 2
