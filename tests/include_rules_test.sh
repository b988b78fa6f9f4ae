#!/usr/bin/env bash
# scripts/check_includes.sh passes on this repository and fails, naming the file, on small trees
# that break each of its rules.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
check="$here/scripts/check_includes.sh"

bash "$check" "$here"

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# expect_broken FILE LINE: a tree holding only FILE with the #include LINE must fail the check
# and name FILE.
expect_broken() {
  local file=$1 line=$2 tree out
  tree=$(mktemp -d "$scratch/tree.XXXX")
  mkdir -p "$tree/$(dirname "$file")"
  printf '%s\n' "$line" > "$tree/$file"
  if out=$(bash "$check" "$tree" 2>&1); then
    echo "FAIL: $file with '$line' passed the check"; exit 1
  fi
  grep -q "$file" <<< "$out" || { echo "FAIL: the report does not name $file:"; echo "$out"; exit 1; }
  echo "ok: $file with '$line' is refused"
}
expect_broken models/plan.h '#include "grpcpp/grpcpp.h"'
expect_broken models/codec.cc '#include "glean/v1/model.pb.h"'
expect_broken sim/scene.h '#include <google/protobuf/message.h>'
expect_broken base/thread_pool.h '#include "models/plan.h"'
expect_broken models/plan_loop.cc '#include "server/plan_call.h"'
expect_broken models/train_loop.cc '#include "train/train_job.h"'
expect_broken rpc/server_builder.h '#include "sim/scene.h"'
expect_broken client/planner_client.h '#include "grpcpp/channel.h"'
expect_broken flags/parse_command_line.cc '#include "base/status_macros.h"'
expect_broken models/plan.cc '#include "sweep/trial_job.h"'
expect_broken train/train_job.cc '#include "experiments/arm_runs.h"'
expect_broken rpc/run_daemon.cc '#include "server/planner_daemon.h"'
expect_broken server/planner_service.cc '#include "client/planner_client.h"'
expect_broken sim/demonstrator.cc '#include "experiments/arm_runs.h"'
expect_broken client/internal/planner_convert.cc '#include "server/planner_proto.h"'
expect_broken experiments/arm_runs.cc '#include "cli/plan_files.h"'
expect_broken experiments/arm_closed_loop.cc '#include "sim/scene.h"'
expect_broken experiments/arm_report.cc '#include "sim/arm_model.h"'
expect_broken sweep/trial_job.cc '#include "cli/plan_files.h"'

# What the rules allow: the proto side of models/ and sim/, and the client's private headers.
tree=$(mktemp -d "$scratch/tree.XXXX")
mkdir -p "$tree/models/io" "$tree/sim/service" "$tree/client/internal"
echo '#include "glean/v1/model.pb.h"' > "$tree/models/io/model_file.cc"
echo '#include "grpcpp/grpcpp.h"' > "$tree/sim/service/simulator_service.h"
echo '#include "grpcpp/channel.h"' > "$tree/client/internal/grpc_call_util.h"
mkdir -p "$tree/experiments" "$tree/train"
echo '#include "sim/arm_frame.h"' > "$tree/experiments/arm_runs.cc"
echo '#include "models/train_loop.h"' > "$tree/train/train_job.cc"
bash "$check" "$tree"
echo "include rules test: 20 passed, 0 failed"
