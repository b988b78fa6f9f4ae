#!/usr/bin/env bash
# The closed-loop arm experiments of docs/experiments/arm.md ("Closed loop"): glean-server and
# glean-sim on loopback, then `glean experiment arm --closed_loop` on data/arm_refspread for each
# network, without and with the task block moved 3 cm at frame 8. Resumable: rerun to continue.
#   ARM_TESTS=20 ARM_RUNS=10 (the paper's protocol; the defaults), MODELS=a,b (default: the five
#   networks below), PERTURB=0 skips the moved-block runs, REAL_TIME=1 paces glean-sim to the
#   wall clock (one 0.1 s frame per frame), OUT=DIR writes elsewhere.
# Writes build/experiment_closed_loop/<model>[_perturb]/. Needs a built tree (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
models=${MODELS:-arm_refspread_intermediate,arm_refspread_weak,arm_refspread_strong,arm_refspread_si,arm_refspread_fm}
run=${OUT:-build/experiment_closed_loop}
sim_flags=()
[ "${REAL_TIME:-0}" = 1 ] && sim_flags+=(--real_time)
source scripts/start_daemons.sh

IFS=, read -r -a model_list <<< "$models"
for model in "${model_list[@]}"; do
  variants=("")
  [ "${PERTURB:-1}" = 1 ] && variants+=("8:3")
  for perturb in "${variants[@]}"; do
    out="$run/$model${perturb:+_perturb}"
    echo
    echo "== closed loop: $model${perturb:+, task block moved 3 cm at frame 8} -> $out"
    ./build/bin/glean experiment arm --planner "$server" --sim "$sim" --test data/arm_refspread \
      --max_tests "${ARM_TESTS:-20}" --runs "${ARM_RUNS:-10}" --in_flight 2 --closed_loop \
      ${perturb:+--perturb "$perturb"} --models "$model" --out "$out" --resume
  done
done
