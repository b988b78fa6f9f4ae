#!/usr/bin/env bash
# Fails when clang-format (the repository's .clang-format) would change a C++ file.
set -euo pipefail
cd "$(dirname "$0")/.."
bad=$(git ls-files '*.cc' '*.h' | xargs clang-format --dry-run -Werror 2>&1 | grep -oE '^[^:]+\.(cc|h)' | sort -u || true)
if [ -n "$bad" ]; then
  echo "clang-format would change:"; echo "$bad"; exit 1
fi
echo "format: clean"
