#!/usr/bin/env bash
# Sets up the machine, builds, and runs the main job with the shipped models:
#  1. the paper's 2D experiment (prior generation, target regeneration, plan generation on the
#     test sequences and the centre goals) with the weak, intermediate and strong networks;
#  2. glean-server with every shipped model and glean-sim, both on loopback, and a short run of
#     the arm experiment against them on each arm dataset: plans from the server executed in the
#     simulator, and the one-step look-ahead comparison on the served model files;
#  3. the arm experiment's plans again with the blocks held over the first frames (beyond the
#     paper);
#  4. the served `arm` network in closed loop (beyond the paper): replanned at every frame while
#     glean-sim executes, beside the same plans executed blind.
# Tables are printed beside the paper's. RUNS=10 ARM_TESTS=20 ARM_RUNS=10 gives the full
# experiments (the arm one takes hours on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh > build.log 2>&1 || { tail -50 build.log; exit 1; }
latest() { echo "$(ls -d model_repository/"$1"/*/ | sort -V | tail -1)model.pb"; }
models="$(latest branching_weak),$(latest branching_intermediate),$(latest branching_strong)"
./build/bin/glean experiment branching --models "$models" \
  --test data/branching_path/test --center data/branching_path/test_center \
  --train_data data/branching_path/train/path_2g_60_softmax10.npy \
  --runs "${RUNS:-2}" --out build/experiment_branching

# The daemons, on free loopback ports; stopped (SIGTERM, drained) however this script ends.
run=build/main_job
source scripts/start_daemons.sh

# One experiment per dataset, each with the models trained on it: data/arm (the paper's sigma =
# 3 cm scene spread), data/arm_refspread (the spread of the authors' published test files),
# data/arm_refspread_closed (those scenes; the gripper stays closed to the end of each
# demonstration, as in the reference's) and data/arm_recover (those scenes with demonstrations
# that recover from joint noise, off-centre grasps and moved blocks).
served_on() {  # the shipped models whose config trains on data/$1
  grep -l "train_data: \"../../data/$1/train.npy\"" model_repository/*/*/config.textproto |
    cut -d/ -f2 | sort -u | paste -sd, - || true
}
for data in arm arm_refspread arm_refspread_closed arm_recover; do
  models=$(served_on "$data")
  [ -n "$models" ] || continue
  echo
  echo "== arm experiment on data/$data: $models"
  ./build/bin/glean experiment arm --planner "$server" --sim "$sim" --test "data/$data" \
    --max_tests "${ARM_TESTS:-4}" --runs "${ARM_RUNS:-1}" --in_flight 2 \
    --model_repository model_repository --out "build/experiment_$data" \
    --models "$models"
done

# Beyond the paper: the same plans with the blocks held at their initial positions over frames
# 1..17 (they do not move before the arm reaches them; docs/experiments/arm.md).
models=arm_refspread_intermediate,arm_refspread_intermediate_init20
echo
echo "== arm experiment on data/arm_refspread, blocks held over frames 1..17: $models"
./build/bin/glean experiment arm --planner "$server" --sim "$sim" --test data/arm_refspread \
  --max_tests "${ARM_TESTS:-4}" --runs "${ARM_RUNS:-1}" --in_flight 2 --hold_frames 17 \
  --out build/experiment_arm_refspread_hold --models "$models"

# Beyond the paper: online planning in closed loop with the served `arm` network and the
# server's step defaults (docs/experiments/arm.md, "Closed loop").
echo
echo "== arm experiment in closed loop on data/arm_refspread: arm"
./build/bin/glean experiment arm --planner "$server" --sim "$sim" --test data/arm_refspread \
  --max_tests "${ARM_TESTS:-4}" --runs "${ARM_RUNS:-1}" --in_flight 2 --closed_loop \
  --out build/experiment_arm_closed_loop_main --models arm
