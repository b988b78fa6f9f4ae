#!/usr/bin/env bash
# Trains the arm models, 100,000 epochs each: GLean with the three meta-priors of Table exp2w and
# one 2.5x stronger, then FM and SI, on data/arm/train.npy; installs each in
# model_repository/<name>/<version>/.
# Resumable: rerun after an interruption and each training continues from its last checkpoint.
# MODELS="arm_intermediate" bash scripts/train_arm_models.sh trains only the named ones; GLEAN names
# the glean binary (default build/bin/glean).
set -euo pipefail
cd "$(dirname "$0")/.."
version=${VERSION:-1}
glean=${GLEAN:-./build/bin/glean}
models=${MODELS:-arm_intermediate arm_weak arm_strong arm_stronger arm_fm arm_si}
# data/arm/train.npy is not tracked (13 MB); glean-sim regenerates it bit for bit from seed 2020.
if [ ! -f data/arm/train.npy ]; then
  tmp=$(mktemp -d)
  ./build/bin/glean-sim generate --train 120 --test 20 --seed 2020 --out "$tmp" > /dev/null
  cmp -s "$tmp/train.csv" data/arm/train.csv ||
    { echo "train_arm_models: regenerated data differ from data/arm/train.csv" >&2; exit 1; }
  mv "$tmp/train.npy" data/arm/train.npy
  rm -rf "$tmp"
fi
for name in $models; do
  config=models/configs/$name.textproto
  [ -f "$config" ] || { echo "train_arm_models: no $config" >&2; exit 1; }
  work=build/training/$name
  resume=()
  [ -f "$work/checkpoint.pb" ] && resume=(--resume)
  "$glean" train --config "$config" --out "$work" "${resume[@]}"
  mkdir -p "model_repository/$name/$version"
  cp "$work/model.pb" "$work/config.textproto" "model_repository/$name/$version/"
done
