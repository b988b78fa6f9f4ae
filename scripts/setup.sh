#!/usr/bin/env bash
# Installs the Debian packages that glean's build, tests and tools need, when they are missing.
# Safe to run again: it installs nothing that is already there.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libeigen3-dev libode-dev libabsl-dev prometheus-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-grpcio python3-protobuf python3-prometheus-client
  python3-pip python3-venv python3-setuptools python3-wheel python3-yaml python3-kubernetes
  prometheus docker-compose
  clang-format openssl libssl-dev libcli11-dev
  clang libclang-rt-14-dev libfuzzer-14-dev dpkg-dev  # the sanitizer builds and the fuzzers
  clang-tidy  # scripts/tidy.sh
  slurm-wlm slurm-client munge  # scripts/slurm_cluster.sh's cluster, for the Slurm sweeps
  stress-ng  # scripts/test_under_load.sh: the suite with both cores kept busy
)
# kubectl for deploy/k8s's offline checks: Debian's, unless one is installed already (another
# kubectl package owns /usr/bin/kubectl, and a newer one checks more).
command -v kubectl > /dev/null || packages+=(kubernetes-client)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
