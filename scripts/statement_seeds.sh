#!/usr/bin/env bash
# The 2D networks trained by scripts/pvrnn_statement.py (the independent numpy statement of the
# reference) instead of glean's trainer, then scored by `glean experiment branching` exactly as
# the shipped ones (RUNS plans per test sequence). PRIORS and SEEDS choose the networks
# (SEEDS_<prior> overrides SEEDS for one prior); JOBS trainings run at once (each about 20 minutes
# on one core). Resumable: finished models are kept and a stopped training continues from its
# checkpoint. Writes build/statement/statement.md.
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${SEEDS:-0 1 2 3}
priors=${PRIORS:-weak strong}
runs=${RUNS:-10}
jobs=${JOBS:-2}
glean=${GLEAN:-./build/bin/glean}
work=build/statement
mkdir -p "$work"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1  # one core per training; JOBS sets the spread
todo=()
models=()
for prior in $priors; do
  prior_seeds=SEEDS_$prior
  for s in ${!prior_seeds:-$seeds}; do
    name=branching_${prior}_statement_seed$s
    models+=("$work/$name.pb")
    [ -f "$work/$name.pb" ] || todo+=("$prior $s $name")
  done
done
train_one() {
  /usr/bin/python3 scripts/pvrnn_statement.py train \
    --template "model_repository/branching_$1/1/model.pb" \
    --data data/branching_path/train/path_2g_60_softmax10.npy --seed "$2" --name "$3" \
    --out "$work/$3.pb" > "$work/$3.log" 2>&1 && echo "trained $3"
}
export -f train_one
export work
if ((${#todo[@]})); then
  printf '%s\n' "${todo[@]}" | xargs -P "$jobs" -L 1 bash -c 'train_one "$@"' _
fi
"$glean" experiment branching --models "$(IFS=,; echo "${models[*]}")" \
  --test data/branching_path/test --runs "$runs" --out "$work/experiment" > /dev/null
/usr/bin/python3 - "$work" <<'PY'
import json, statistics, sys
work = sys.argv[1]
with open(f"{work}/experiment/results.json") as f:
    models = json.load(f)["models"]
reference = {"weak": (0.045, 2.5e-5), "intermediate": (0.030, 4.6e-4), "strong": (0.037, 8.5e-4)}
rows = ["| network | RMSE +- sd over runs | GD raw | KLD_pq sum |", "|---|---|---|---|"]
by_prior = {}
for m in models:
    rmse, gd = statistics.mean(m["rmse"]), statistics.mean(m["gd_raw"])
    kld = statistics.mean(m["kld_pq_sum"])
    rows.append(f"| {m['name']} | {rmse:.4f} +- {statistics.stdev(m['rmse']):.4f} | {gd:.2e} | "
                f"{kld:.2f} |")
    by_prior.setdefault(m["name"].split("_")[1], []).append((rmse, gd))
rows += ["", "| meta-prior | statement seeds | RMSE mean (min-max) | GD mean | reference RMSE, GD |",
         "|---|---|---|---|---|"]
for prior, v in by_prior.items():
    r, g = [x[0] for x in v], [x[1] for x in v]
    ref_rmse, ref_gd = reference[prior]
    rows.append(f"| {prior} | {len(v)} | {statistics.mean(r):.4f} ({min(r):.4f}-{max(r):.4f}) | "
                f"{statistics.mean(g):.2e} | {ref_rmse}, {ref_gd:.1e} |")
text = "\n".join(rows) + "\n"
with open(f"{work}/statement.md", "w") as f:
    f.write(text)
print(text, end="")
PY
