#!/usr/bin/env bash
# The 2D experiment over training seeds: trains the three 2D networks with seeds 0..SEEDS-1
# (50,000 epochs each, as the shipped ones, which are seed 0), runs `glean experiment branching`
# on each seed's three networks (RUNS plans per test sequence), and writes the plan figures of
# every seed and their mean and sd to build/seeds/seeds.md. Resumable: finished trainings and
# experiments are kept.
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${SEEDS:-10}
runs=${RUNS:-10}
glean=${GLEAN:-./build/bin/glean}
work=build/seeds
mkdir -p "$work/configs"
for ((s = 0; s < seeds; ++s)); do
  paths=()
  for prior in weak intermediate strong; do
    name=branching_${prior}_seed$s
    config=$work/configs/$name.textproto
    sed -e "s/^name: .*/name: \"$name\"/" -e "s/^seed: .*/seed: $s/" \
      -e "s#^train_data: \"../../#train_data: \"$PWD/#" \
      "models/configs/branching_$prior.textproto" > "$config"
    out=$work/$name
    if [ ! -f "$out/model.pb" ]; then
      resume=()
      [ -f "$out/checkpoint.pb" ] && resume=(--resume)
      "$glean" train --config "$config" --out "$out" "${resume[@]}"
    fi
    paths+=("$out/model.pb")
  done
  if [ ! -f "$work/experiment_seed$s/results.json" ]; then
    "$glean" experiment branching --models "$(IFS=,; echo "${paths[*]}")" \
      --test data/branching_path/test --runs "$runs" --out "$work/experiment_seed$s" > /dev/null
  fi
done
python3 - "$work" "$seeds" <<'PY'
import json, statistics, sys
work, seeds = sys.argv[1], int(sys.argv[2])
rows = {p: [] for p in ("weak", "intermediate", "strong")}
for s in range(seeds):
    with open(f"{work}/experiment_seed{s}/results.json") as f:
        for m in json.load(f)["models"]:
            prior = m["name"].split("_")[1]
            rows[prior].append((s, statistics.mean(m["rmse"]), statistics.mean(m["gd_raw"]),
                                statistics.mean(m["kld_pq_sum"])))
reference = {"weak": (0.045, 2.5e-5), "intermediate": (0.030, 4.6e-4), "strong": (0.037, 8.5e-4)}
out = ["| meta-prior | seed | RMSE | GD | KLD_pq sum |", "|---|---|---|---|---|"]
for prior, r in rows.items():
    for s, rmse, gd, kld in r:
        out.append(f"| {prior} | {s} | {rmse:.4f} | {gd:.2e} | {kld:.2f} |")
out += ["", "| meta-prior | seeds | RMSE mean +- sd (min-max) | GD mean +- sd | reference RMSE, GD |"
        " seeds at or below the reference RMSE |", "|---|---|---|---|---|---|"]
for prior, r in rows.items():
    rm = [x[1] for x in r]; gd = [x[2] for x in r]
    sd = lambda v: statistics.stdev(v) if len(v) > 1 else 0.0
    ref = reference[prior]
    out.append(f"| {prior} | {len(r)} | {statistics.mean(rm):.4f} +- {sd(rm):.4f} "
               f"({min(rm):.4f}-{max(rm):.4f}) | {statistics.mean(gd):.2e} +- {sd(gd):.2e} | "
               f"{ref[0]}, {ref[1]:.1e} | {sum(v <= ref[0] for v in rm)} of {len(rm)} |")
text = "\n".join(out) + "\n"
with open(f"{work}/seeds.md", "w") as f:
    f.write(text)
print(text)
PY
