#!/usr/bin/env bash
# The closed-loop evaluation of the served `arm` network with its own step options (the server's
# defaults, and the 200 iterations per step its model file carries; FLAGS adds others, e.g.
# FLAGS="--step_iterations 20"; docs/experiments/arm.md, "Closed loop"): on the 20 test scenes of data/arm_refspread, 10 runs each, undisturbed; the
# task block moved 3 cm at frame 8 and 1 deg of joint noise per frame, RUNS_DISTURBED runs each
# (default 10); and the same three on the 20 test scenes of another generator seed
# (data/arm_refspread_seed7), which no setting was chosen on. Each writes its tables, runs.tsv
# and plots under OUT (default build/experiment_arm_closed_loop); MODEL names the served network
# (default arm). Resumable: rerun to continue.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-build/experiment_arm_closed_loop}
model=${MODEL:-arm}
runs=${RUNS:-10}
disturbed=${RUNS_DISTURBED:-10}
export FLAGS=${FLAGS:-}
OUT=$out MODELS=$model ARM_RUNS=$runs PERTURB=0 bash scripts/closed_loop_experiments.sh
OUT=$out MODELS=$model ARM_RUNS=$disturbed NOMINAL=0 PERTURBS="8:3 joints:1" \
  bash scripts/closed_loop_experiments.sh
OUT=$out/seed7 TEST=data/arm_refspread_seed7 MODELS=$model ARM_RUNS=$disturbed \
  PERTURBS="8:3 joints:1" bash scripts/closed_loop_experiments.sh
python3 scripts/summarize_runs.py "$out/$model" "$out/${model}_perturb" \
  "$out/${model}_perturb_joints_1" "$out/seed7/$model" "$out/seed7/${model}_perturb" \
  "$out/seed7/${model}_perturb_joints_1"
