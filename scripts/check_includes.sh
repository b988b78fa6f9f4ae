#!/usr/bin/env bash
# Fails when a C++ file breaks the include rules of docs/architecture.md:
#  * models/ (outside models/io/) and sim/ (outside sim/service/) see no gRPC and no generated
#    proto header: the numerics and the physics stay free of the wire;
#  * base/ includes nothing of the project's but base/;
#  * models/ includes nothing from the daemons, the client side, the simulator or the training
#    job above it (train/);
#  * rpc/ includes nothing from models/ or sim/;
#  * the client library's public headers (outside client/internal/) carry no gRPC types.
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
ours='models/|train/|server/|sim/|client/|cli/|experiments/|rpc/|proto/|glean/v1/'
rule "models/ sees no gRPC or proto" models models/io '*.[ch]*' "$wire"
rule "sim/ physics sees no gRPC or proto" sim sim/service '*.[ch]*' "$wire"
rule "base/ includes only base/" base "" '*.[ch]*' "$ours"
rule "models/ includes no daemon, client, simulator or training-job code" models "" '*.[ch]*' \
  'train/|server/|sim/|client/|cli/|experiments/|rpc/'
rule "rpc/ includes no models/ or sim/" rpc "" '*.[ch]*' 'models/|sim/'
rule "client/ headers carry no gRPC types" client client/internal '*.h' "$wire"

if [ "$violations" -ne 0 ]; then
  echo "include rules: $violations broken"
  exit 1
fi
echo "include rules: clean"
