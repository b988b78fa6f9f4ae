#!/usr/bin/env bash
# Trains the paper's three 2D networks (50,000 epochs each) and installs them in
# model_repository/<name>/<version>/. Resumable: rerun after an interruption and each training
# continues from its last checkpoint.
set -euo pipefail
cd "$(dirname "$0")/.."
version=${VERSION:-1}
for prior in weak intermediate strong; do
  name=branching_$prior
  work=build/training/$name
  resume=()
  [ -f "$work/checkpoint.pb" ] && resume=(--resume)
  ./build/bin/glean train --config "models/configs/$name.textproto" --out "$work" "${resume[@]}"
  mkdir -p "model_repository/$name/$version"
  cp "$work/model.pb" "$work/config.textproto" "model_repository/$name/$version/"
done
