#!/usr/bin/env bash
# Fails when a C++ file breaks the include rules of docs/architecture.md:
#  * models/ (outside models/io/) and sim/ (outside sim/service/) see no gRPC and no generated
#    proto header: the numerics and the physics stay free of the wire;
#  * base/ and flags/ include nothing of the project's but themselves;
#  * models/ includes nothing from the daemons, the client side, the simulator or the jobs above
#    it (train/, sweep/);
#  * train/ includes only models/, base/ and itself;
#  * rpc/ includes nothing from models/, sim/ or anything built on it;
#  * server/ and sim/ include nothing of each other's, of the client side, of the experiments,
#    the sweep or the training job;
#  * client/ includes only base/ and the generated proto headers, and its public headers (outside
#    client/internal/) carry no gRPC types;
#  * experiments/ includes nothing from cli/, sweep/, the daemons or the training job, and of
#    sim/ only the arm frame (sim/arm_frame.h);
#  * sweep/ includes nothing from cli/ or the daemons.
# Usage: check_includes.sh [ROOT] (default: the repository this script is in).
set -euo pipefail
root=${1:-"$(cd "$(dirname "$0")/.." && pwd)"}
cd "$root"

violations=0
# rule NAME DIR EXCLUDE_DIR NAME_GLOB PATTERN: every #include line in the files NAME_GLOB under
# DIR (not under EXCLUDE_DIR) whose header matches PATTERN is a violation.
rule() {
  local name=$1 dir=$2 exclude=$3 glob=$4 pattern=$5
  [ -d "$dir" ] || return 0
  local hits
  hits=$(find "$dir" -name "$glob" ${exclude:+-not -path "$exclude/*"} -print0 |
    xargs -0 -r grep -nHE "^[[:space:]]*#[[:space:]]*include[[:space:]]*[<\"]($pattern)" || true)
  if [ -n "$hits" ]; then
    echo "include rule '$name' broken:"
    echo "$hits" | sed 's/^/  /'
    violations=$((violations + 1))
  fi
}

wire='grpc|grpcpp/|grpc\+\+/|google/protobuf/|[^">]*\.pb\.h|glean/v1/'
ours='models/|train/|server/|sim/|client/|cli/|experiments/|rpc/|proto/|glean/v1/|flags/|sweep/'
rule "models/ sees no gRPC or proto" models models/io '*.[ch]*' "$wire"
rule "sim/ physics sees no gRPC or proto" sim sim/service '*.[ch]*' "$wire"
rule "base/ includes only base/" base "" '*.[ch]*' "$ours"
rule "flags/ includes only flags/" flags "" '*.[ch]*' \
  'base/|models/|train/|server/|sim/|client/|cli/|experiments/|rpc/|proto/|glean/v1/|sweep/'
rule "models/ includes no daemon, client, simulator, training-job or sweep code" models "" \
  '*.[ch]*' 'train/|server/|sim/|client/|cli/|experiments/|rpc/|sweep/|flags/'
rule "train/ includes only models/, base/ and train/" train "" '*.[ch]*' \
  'server/|sim/|client/|cli/|experiments/|rpc/|sweep/|flags/|glean/v1/'
rule "rpc/ includes no models/, sim/ or what is built on rpc/" rpc "" '*.[ch]*' \
  'models/|sim/|server/|client/|cli/|experiments/|sweep/|train/'
rule "server/ includes no simulator, client, experiment, sweep or training-job code" server "" \
  '*.[ch]*' 'sim/|client/|cli/|experiments/|sweep/|train/'
rule "sim/ includes no planner, client, experiment, sweep or training-job code" sim "" '*.[ch]*' \
  'server/|client/|cli/|experiments/|sweep/|train/'
rule "client/ includes only base/, client/ and the generated proto headers" client "" '*.[ch]*' \
  'models/|train/|server/|sim/|cli/|experiments/|rpc/|sweep/|flags/'
rule "client/ headers carry no gRPC types" client client/internal '*.h' "$wire"
rule "experiments/ includes no cli, sweep, daemon or training-job code" experiments "" '*.[ch]*' \
  'cli/|sweep/|server/|rpc/|train/|flags/|sim/([^a]|a[^r]|ar[^m]|arm[^_]|arm_[^f])'  # but arm_frame.h
rule "sweep/ includes no cli or daemon code" sweep "" '*.[ch]*' 'cli/|server/|rpc/|flags/|sim/'

if [ "$violations" -ne 0 ]; then
  echo "include rules: $violations broken"
  exit 1
fi
echo "include rules: clean"
