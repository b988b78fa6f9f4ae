#!/usr/bin/env bash
# Checks that two glean binaries compute the same bits: a change that means to alter no arithmetic
# (a refactor, a build change) is run against the binary before it, on one machine. Trains short
# runs of the three 2D meta-priors and of the arm's GLean, FM and SI networks, and makes eight
# plans (2D and arm, every family, two seeds), with each binary; then compares the trained
# weights, A and losses (the model files without their wall times and revisions) and the plans'
# CSV byte for byte. Prints one line per comparison and fails on the first difference it lists.
# Usage: scripts/compare_builds.sh OLD_GLEAN NEW_GLEAN [OUT]   (OUT default: build/compare_builds)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: compare_builds.sh OLD_GLEAN NEW_GLEAN [OUT]" >&2; exit 2; }
old=$(realpath "$1")
new=$(realpath "$2")
out=${3:-build/compare_builds}
rm -rf "$out"
mkdir -p "$out/configs" "$out/old" "$out/new"

# name:config:epochs. Short runs: the arithmetic of every epoch is the same code.
trainings=(
  branching_weak:models/configs/branching_weak.textproto:300
  branching_intermediate:models/configs/branching_intermediate.textproto:300
  branching_strong:models/configs/branching_strong.textproto:300
  arm_intermediate_init20:models/configs/arm_refspread_closed_intermediate_init20.textproto:40
  arm_fm:models/configs/arm_refspread_fm.textproto:20
  arm_si:models/configs/arm_refspread_si.textproto:20
)
# model:test csv:sequence:seed:iterations:candidates (init and goal from that test sequence)
plans=(
  branching_weak/1:data/branching_path/test/path_2g_test_0_softmax10.csv:0:0:200:8
  branching_strong/1:data/branching_path/test/path_2g_test_3_softmax10.csv:0:3:200:8
  branching_intermediate/1:data/branching_path/test/path_2g_test_12_softmax10.csv:0:5:200:8
  arm/1:data/arm_refspread/test.csv:0:0:60:4
  arm/1:data/arm_refspread/test.csv:7:7:60:4
  arm_refspread_fm/1:data/arm_refspread/test.csv:2:0:20:2
  arm_refspread_si/1:data/arm_refspread/test.csv:3:0:20:2
  arm_refspread_intermediate/1:data/arm_refspread/test.csv:4:1:60:4
)

# The config with its training data as an absolute path (the tracked train.csv where the
# untracked train.npy has not been regenerated) and the given epoch count.
short_config() {
  local config=$1 epochs=$2 dir data
  dir=$(cd "$(dirname "$config")" && pwd)
  data=$(sed -n 's#^train_data: "\(.*\)"#\1#p' "$config")
  [[ $data = /* ]] || data=$dir/$data
  [ -f "$data" ] || data=${data%.npy}.csv
  sed -e "s#^epochs: .*#epochs: $epochs#" -e "s#^train_data: .*#train_data: \"$data\"#" "$config"
}

# A model file as text, without what differs from run to run by design.
model_text() {
  protoc --proto_path=proto --decode=glean.v1.Model glean/v1/model.proto < "$1" |
    grep -vE '^\s*(wall_time_s|glean_version|content_sha256):'
}

# Sequence k of a wide CSV (columns s<k>_d<d>) as a CSV of its own.
one_sequence() {
  python3 - "$1" "$2" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
k = sys.argv[2]
keep = [0] + [i for i, name in enumerate(rows[0]) if name.startswith(f"s{k}_d")]
out = csv.writer(sys.stdout, lineterminator="\n")
for row in rows:
    out.writerow([row[i].replace(f"s{k}_", "s0_", 1) if row is rows[0] else row[i] for i in keep])
PY
}

status=0
for t in "${trainings[@]}"; do
  IFS=: read -r name config epochs <<< "$t"
  short_config "$config" "$epochs" > "$out/configs/$name.textproto"
  for side in old new; do
    bin=$old
    [ $side = new ] && bin=$new
    "$bin" train --config "$out/configs/$name.textproto" --out "$out/$side/train/$name" \
      --threads 2 > "$out/$side/$name.train.log" 2>&1 ||
      { echo "compare_builds: $side training of $name failed:"; tail -5 "$out/$side/$name.train.log"; exit 1; }
  done
  # Decoded to files first, so that a file protoc cannot read fails the run instead of comparing
  # two empty texts.
  model_text "$out/old/train/$name/model.pb" > "$out/old/$name.model.txt"
  model_text "$out/new/train/$name/model.pb" > "$out/new/$name.model.txt"
  [ -s "$out/old/$name.model.txt" ] || { echo "compare_builds: $name: empty model text"; exit 1; }
  if cmp -s "$out/old/$name.model.txt" "$out/new/$name.model.txt"; then
    echo "same   training $name ($epochs epochs)"
  else
    echo "DIFFER training $name ($epochs epochs)"
    status=1
  fi
done

i=0
for p in "${plans[@]}"; do
  IFS=: read -r model test sequence seed iterations candidates <<< "$p"
  i=$((i + 1))
  one_sequence "$test" "$sequence" > "$out/configs/plan_$i.csv"
  for side in old new; do
    bin=$old
    [ $side = new ] && bin=$new
    mkdir -p "$out/$side/plans"
    "$bin" plan --model "model_repository/$model/model.pb" --init "$out/configs/plan_$i.csv" --goal "$out/configs/plan_$i.csv" \
      --seed "$seed" --iterations "$iterations" --candidates "$candidates" --threads 2 \
      --out "$out/$side/plans/$i.csv" > /dev/null 2>&1 ||
      { echo "compare_builds: $side plan $i ($model) failed"; exit 1; }
  done
  if cmp -s "$out/old/plans/$i.csv" "$out/new/plans/$i.csv"; then
    echo "same   plan $i: $model, test $sequence, seed $seed, $iterations iterations x $candidates candidates"
  else
    echo "DIFFER plan $i: $model seed $seed"
    status=1
  fi
done
exit $status
