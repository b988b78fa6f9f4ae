#!/usr/bin/env bash
# The closed-loop arm experiments of docs/experiments/arm.md ("Closed loop"): glean-server and
# glean-sim on loopback, then `glean experiment arm --closed_loop` on data/arm_refspread for each
# network, without and with the task block moved 3 cm at frame 8. Resumable: rerun to continue.
#   ARM_TESTS=20 ARM_RUNS=10 (the paper's protocol; the defaults), MODELS=a,b (default: the five
#   networks below), PERTURB=0 skips the moved-block runs, REAL_TIME=1 paces glean-sim to the
#   wall clock (one 0.1 s frame per frame), OUT=DIR writes elsewhere, TEST=DIR takes the test
#   scenes from another dataset (default data/arm_refspread), PERTURBS="8:3 joints:1" names the
#   disturbed runs (default 8:3; each writes <model>_perturb[_N]), FLAGS="--goal_weight 3 ..."
#   passes more `glean experiment arm` flags (the step options), CONTACT_RULE=stall runs glean-sim
#   with the old contact rule, NOMINAL=0 runs only the disturbed ones.
# Writes build/experiment_closed_loop/<model>[_perturb]/. Needs a built tree (scripts/build.sh;
# BIN=DIR takes the binaries from another, e.g. BIN=build-pinned/bin; REPO=DIR serves that model
# repository).
set -euo pipefail
cd "$(dirname "$0")/.."
models=${MODELS:-arm_refspread_intermediate,arm_refspread_weak,arm_refspread_strong,arm_refspread_si,arm_refspread_fm}
run=${OUT:-build/experiment_closed_loop}
sim_flags=()
[ "${REAL_TIME:-0}" = 1 ] && sim_flags+=(--real_time)
sim_flags+=(--contact_rule "${CONTACT_RULE:-slide}")
test_data=${TEST:-data/arm_refspread}
read -r -a extra_flags <<< "${FLAGS:-}"
read -r -a perturbs <<< "${PERTURBS:-8:3}"
source scripts/start_daemons.sh

IFS=, read -r -a model_list <<< "$models"
for model in "${model_list[@]}"; do
  variants=()
  [ "${NOMINAL:-1}" = 1 ] && variants+=("")
  [ "${PERTURB:-1}" = 1 ] && variants+=("${perturbs[@]}")
  for perturb in "${variants[@]}"; do
    case "$perturb" in
      "") out="$run/$model" ;;
      8:3) out="$run/${model}_perturb" ;;
      *) out="$run/${model}_perturb_${perturb//[:,]/_}" ;;
    esac
    echo
    echo "== closed loop: $model${perturb:+, --perturb $perturb} -> $out"
    "${BIN:-./build/bin}"/glean experiment arm --planner "$server" --sim "$sim" --test "$test_data" \
      --max_tests "${ARM_TESTS:-20}" --runs "${ARM_RUNS:-10}" --in_flight 2 --closed_loop \
      ${perturb:+--perturb "$perturb"} ${extra_flags[@]+"${extra_flags[@]}"} --models "$model" \
      --out "$out" --resume
  done
done
