#!/usr/bin/env bash
# Sets up the machine, builds, and runs the main job with the shipped models: a short run of the
# paper's 2D experiment (prior generation, target regeneration, plan generation on the test
# sequences and on the centre goals) with the weak, intermediate and strong networks, printing
# the tables beside the paper's. RUNS=10 gives the full experiment.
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
