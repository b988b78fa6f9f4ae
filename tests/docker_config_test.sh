#!/usr/bin/env bash
# The docker/ files checked by the tools that can without a container engine: docker-compose
# parses and validates compose.yaml, promtool checks prometheus.yml, apt knows every runtime
# package the Dockerfile installs, and every path the Dockerfile copies exists.
set -euo pipefail
cd "$(dirname "$0")/.."

docker-compose -f docker/compose.yaml config -q
echo "compose.yaml: valid"
promtool check config docker/prometheus.yml

# The runtime stage's packages, from the apt-get install line to the rm line.
packages=$(sed -n '/FROM debian:12-slim AS runtime/,/rm -rf/p' docker/Dockerfile |
  grep -oE '\blib[a-z0-9+.-]+\b' | grep -v '^lib/apt' | sort -u)
[ -n "$packages" ] || { echo "no runtime packages found in docker/Dockerfile"; exit 1; }
for p in $packages; do
  apt-cache show "$p" > /dev/null 2>&1 || { echo "Dockerfile: no Debian package '$p'"; exit 1; }
done
echo "Dockerfile: runtime packages known to apt: $(echo $packages | wc -w)"

# Sources of COPY lines that come from the build context (not --from=...).
grep -E '^COPY ' docker/Dockerfile | grep -v -- '--from=' | sed -E 's/^COPY (--chown=[^ ]+ )?//' |
  while read -r line; do
    set -- $line
    while [ $# -gt 1 ]; do
      [ "$1" = "." ] || [ -e "$1" ] || { echo "Dockerfile: COPY source '$1' is missing"; exit 1; }
      shift
    done
  done
echo "Dockerfile: COPY sources present"

# Every binary the images start is a target of the build.
for bin in glean-server glean-sim glean; do
  grep -rqE "(add|glean)_executable\($bin\b" --include=CMakeLists.txt . ||
    { echo "Dockerfile: no CMake target builds '$bin'"; exit 1; }
done
echo "Dockerfile: binaries are build targets"
