#!/usr/bin/env bash
# Sets up the machine, builds, and runs the main job with the shipped models: prior generation
# (60 samples) with each 2D network, printing the left/right goal split beside the paper's
# Table unddist.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh > build.log 2>&1 || { tail -50 build.log; exit 1; }
seed=${SEED:-0}
printf '\nPrior generation, 60 samples, seed %s (paper: Table unddist)\n' "$seed"
printf '%-14s %8s %8s %8s   %s\n' "meta-prior" "left %" "right %" "neither" "paper left/right %"
declare -A paper=([weak]="38.3 / 61.7" [intermediate]="46.7 / 53.3" [strong]="55.0 / 45.0")
for prior in weak intermediate strong; do
  model=$(ls -d model_repository/branching_$prior/*/ | sort -V | tail -1)model.pb
  line=$(./build/bin/glean generate --model "$model" --mode prior --samples 60 --seed "$seed" \
           --out "build/prior_$prior.csv")
  left=$(sed -E 's/.*left ([0-9.]+) %.*/\1/' <<<"$line")
  right=$(sed -E 's/.*right ([0-9.]+) %.*/\1/' <<<"$line")
  neither=$(sed -E 's/.*neither ([0-9]+).*/\1/' <<<"$line")
  printf '%-14s %8s %8s %8s   %s\n' "$prior" "$left" "$right" "$neither" "${paper[$prior]}"
done
printf '\nGenerated trajectories: build/prior_{weak,intermediate,strong}.csv\n'
