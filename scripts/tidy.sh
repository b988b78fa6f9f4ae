#!/usr/bin/env bash
# clang-tidy with the project's check set (.clang-tidy: bugprone, performance and a few
# modernize and readability checks, each exclusion with its reason) over the sources of the
# libraries and binaries, not the tests, with the compile commands of a build tree (TREE, default
# build/, scripts/build.sh's: its generated protobuf headers must exist; GCC's warning flags that
# clang lacks are ignored). Fails on any finding, naming the file, line and check. scripts/test.sh
# runs it over the whole tree. A file takes several CPU-seconds: clang-tidy matches over the gRPC
# and protobuf headers' syntax trees too.
# Usage: scripts/tidy.sh [FILE...]   (default: every non-test .cc of the project's folders)
set -euo pipefail
cd "$(dirname "$0")/.."
tree=${TREE:-build}
[ -f "$tree/compile_commands.json" ] || { echo "tidy: no $tree/compile_commands.json" >&2; exit 2; }
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  mapfile -t files < <(find base flags models train rpc server sim client cli experiments sweep \
    -name '*.cc' ! -name '*_test.cc' | sort)
fi
# The translation units that compile them: the files themselves, or the unity batches that
# include them (each batch checked once; .clang-tidy's header filter covers the included .cc).
unit_list=$(python3 scripts/tidy_sources.py "$tree" "${files[@]}")
mapfile -t units <<< "$unit_list"
# run-clang-tidy takes regular expressions: each unit's path, anchored.
patterns=()
for f in "${units[@]}"; do patterns+=("^${f//./\\.}\$"); done
log=$tree/tidy.log
start=$(date +%s)
status=0
run-clang-tidy -quiet -j "$(nproc)" -p "$tree" -extra-arg=-Wno-unknown-warning-option "${patterns[@]}" > "$log" 2>&1 || status=$?
findings=$(grep -cE '(warning|error): .*\[[a-z]' "$log" || true)
if [ "$status" -ne 0 ] || [ "$findings" -ne 0 ]; then
  grep -E -A3 '(warning|error): ' "$log" | head -200
  echo "tidy: $findings finding(s) in ${#files[@]} files; the whole output is in $log"
  exit 1
fi
echo "tidy: ${#files[@]} files (${#units[@]} translation units) clean in $(( $(date +%s) - start )) s"
