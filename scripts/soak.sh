#!/usr/bin/env bash
# Soaks glean-server and then glean-sim with glean-soak, MINUTES each (default 30), 32 streams,
# building glean-soak (and the daemons) first if needed. Each target's output goes to
# build/soak/<target>.log; exits non-zero when either soak failed (docs/performance.md, "Soak").
# Usage: scripts/soak.sh [MINUTES]
set -euo pipefail
cd "$(dirname "$0")/.."
minutes=${1:-30}
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build --target glean-soak
mkdir -p build/soak
failed=0
for target in planner sim; do
  echo "soak: $target for $minutes minutes -> build/soak/$target.log"
  if build/bin/glean-soak --target="$target" --streams=32 --minutes="$minutes" \
    >"build/soak/$target.log" 2>&1; then
    tail -n 5 "build/soak/$target.log"
  else
    failed=1
    tail -n 25 "build/soak/$target.log"
  fi
done
exit "$failed"
