#!/usr/bin/env bash
# Trains the arm models, 100,000 epochs each, and installs each in model_repository/<name>/<version>/:
#  * on data/arm (scenes scattered with the paper's sigma = 3 cm): GLean with the three meta-priors
#    of Table exp2w and one 2.5x stronger, then FM and SI, and the intermediate one again with the
#    first frame's reconstruction weighted 20x in training (initial_frame_weight);
#  * on data/arm_refspread (scenes scattered as in the authors' published test files): GLean
#    intermediate, strong and weak, SI and FM, and the intermediate and strong ones weighted as
#    above;
#  * on data/arm_refspread_closed (the same scenes; the gripper stays closed to the end of each
#    demonstration, as in the reference's): GLean intermediate, plain and weighted as above;
#  * on data/arm_recover (those scenes, closed to the end, with demonstrations that recover from
#    joint noise, off-centre grasps and moved blocks): GLean intermediate weighted as above, SI
#    and FM;
#  * on data/arm_moves (those scenes, closed to the end, 240 demonstrations, in three of four the
#    task block moved 1.5-4.5 cm away from the other block before the grasp), and on
#    data/arm_moves25 (the same, the block moved in one of four): GLean intermediate weighted as
#    above;
#  * on data/arm_refwide (data/arm_refspread_closed's 120 demonstrations and data/arm_widespread's
#    240, whose blocks spread 4 cm along y): GLean intermediate weighted as above, SI and FM.
# Resumable: rerun after an interruption and each training continues from its last checkpoint.
# MODELS="arm_intermediate" bash scripts/train_arm_models.sh trains only the named ones. Training
# and data generation use the build pinned to x86-64-v3 (the "pinned" preset, built here when
# missing), so any such CPU gives the same weights; GLEAN and GLEAN_SIM name other binaries.
set -euo pipefail
cd "$(dirname "$0")/.."
version=${VERSION:-1}
glean=${GLEAN:-./build-pinned/bin/glean}
glean_sim=${GLEAN_SIM:-./build-pinned/bin/glean-sim}
if [ -z "${GLEAN:-}" ] || [ -z "${GLEAN_SIM:-}" ]; then
  [ -d build-pinned ] || cmake --preset pinned -DGLEAN_BUILD_TESTS=OFF > /dev/null
  cmake --build build-pinned --target glean glean-sim
fi
models=${MODELS:-arm_intermediate arm_weak arm_strong arm_stronger arm_fm arm_si \
  arm_refspread_intermediate arm_refspread_strong arm_refspread_si arm_refspread_fm \
  arm_refspread_weak arm_refspread_intermediate_init20 arm_intermediate_init20 \
  arm_refspread_strong_init20 arm_refspread_closed_intermediate \
  arm_refspread_closed_intermediate_init20 arm_recover_intermediate_init20 arm_recover_si \
  arm_recover_fm arm_moves_intermediate_init20 arm_moves25_intermediate_init20 \
  arm_refwide_intermediate_init20 arm_refwide_si arm_refwide_fm}

# The arguments each dataset was generated with: its generation.txt where it has one (glean-sim
# generate writes it), else the recipes of the datasets made before it did.
generation_args() {
  if [ -f "$1/generation.txt" ]; then
    sed -n 's/^glean-sim generate \(.*\) --out DIR$/\1/p' "$1/generation.txt"
    return
  fi
  local counts="--train 120 --test 20 --seed 2020"
  case "$1" in
    data/arm) echo "$counts" ;;
    data/arm_refspread) echo "$counts --spread_block_x_cm 1.2 --spread_block_y_cm 2.2 --spread_disc_cm 2.3" ;;
    data/arm_refspread_closed)
      echo "$counts --spread_block_x_cm 1.2 --spread_block_y_cm 2.2 --spread_disc_cm 2.3 --open_at_disc=false" ;;
    *) echo "train_arm_models: no generation recipe for $1" >&2; return 1 ;;
  esac
}

# train.npy is not tracked (13-26 MB); glean-sim regenerates it bit for bit.
ensure_train_npy() {
  local dir=$1 args tmp
  [ -f "$dir/train.npy" ] && return 0
  args=$(generation_args "$dir")
  tmp=$(mktemp -d)
  # shellcheck disable=SC2086  # the arguments are separate words
  "$glean_sim" generate $args --out "$tmp" > /dev/null 2>&1
  cmp -s "$tmp/train.csv" "$dir/train.csv" ||
    { echo "train_arm_models: regenerated data differ from $dir/train.csv" >&2; return 1; }
  mv "$tmp/train.npy" "$dir/train.npy"
  rm -rf "$tmp"
}

for name in $models; do
  config=models/configs/$name.textproto
  [ -f "$config" ] || { echo "train_arm_models: no $config" >&2; exit 1; }
  # A .csv training file is tracked; a .npy one is regenerated when missing.
  data_dir=$(sed -n 's#^train_data: "\.\./\.\./\(.*\)/train\.npy"#\1#p' "$config")
  [ -z "$data_dir" ] || ensure_train_npy "$data_dir"
  work=build/training/$name
  resume=()
  [ -f "$work/checkpoint.pb" ] && resume=(--resume)
  "$glean" train --config "$config" --out "$work" "${resume[@]}"
  mkdir -p "model_repository/$name/$version"
  cp "$work/model.pb" "$work/config.textproto" "model_repository/$name/$version/"
done
