#!/usr/bin/env bash
# The docker/ files checked by the tools that can without a container engine: docker-compose
# parses and validates compose.yaml, promtool checks prometheus.yml, apt knows every runtime
# package the Dockerfile installs, every path the Dockerfile copies exists, and
# tests/docker_rules.py holds the images to their operating rules (lean runtime, tests off,
# models mounted, health checks, non-root, the compose flags) and refuses copies that break each.
set -euo pipefail
cd "$(dirname "$0")/.."

docker-compose -f docker/compose.yaml config -q
echo "compose.yaml: valid"
promtool check config docker/prometheus.yml

# The runtime stage's packages, from the apt-get install line to the rm line.
packages=$(sed -n '/FROM debian:12-slim AS runtime/,/rm -rf/p' docker/Dockerfile |
  grep -oE '\blib[a-z0-9+.-]+\b' | grep -v '^lib/apt' | sort -u)
[ -n "$packages" ] || { echo "no runtime packages found in docker/Dockerfile"; exit 1; }
# One apt-cache call for them all (one per package takes seconds); it names the packages it knows.
known=$(apt-cache show --no-all-versions $packages 2> /dev/null | sed -n 's/^Package: //p' | sort -u)
missing=$(comm -23 <(echo "$packages" | tr ' ' '\n') <(echo "$known"))
[ -z "$missing" ] || { echo "Dockerfile: no Debian package: $missing"; exit 1; }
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

# Given the build's bin directory: every shared library the three binaries load belongs to a
# runtime package or to one of their dependencies, so the lean image can start them.
if [ $# -ge 1 ]; then
  closure=$(apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts \
    --no-breaks --no-replaces --no-enhances $packages 2>/dev/null | grep -v '^ ' |
    sed 's/:amd64$//' | sort -u)
  libs=$(for bin in glean-server glean-sim glean; do
    [ -x "$1/$bin" ] || { echo "no binary $1/$bin" >&2; exit 1; }
    ldd "$1/$bin" | awk '/=> \//{print $3}'
  done | sort -u)
  # dpkg lists files under /lib or /usr/lib: look for both spellings of each path.
  paths=$(for lib in $libs; do readlink -f "$lib"; echo "$lib"; done |
    sed -E 's|^/usr/lib/|/lib/|' | sort -u | sed -E 'p; s|^/lib/|/usr/lib/|')
  owners=$(grep -l -F -x -f <(echo "$paths") /var/lib/dpkg/info/*.list | xargs -n1 basename |
    sed -E 's/\.list$//; s/:amd64$//' | sort -u)
  [ -n "$owners" ] || { echo "Dockerfile: no package owns the binaries' libraries"; exit 1; }
  for owner in $owners; do
    grep -qx "$owner" <<< "$closure" ||
      { echo "Dockerfile: runtime lacks '$owner', which the binaries load"; exit 1; }
  done
  echo "Dockerfile: the runtime packages hold all $(echo $libs | wc -w) libraries the binaries load"
fi

# The operating rules, on the real files and on copies that each break one.
rules="/usr/bin/python3 tests/docker_rules.py"
$rules docker/Dockerfile docker/compose.yaml CMakeLists.txt
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# expect_refused FILE SED MESSAGE: FILE (Dockerfile or compose.yaml) edited by SED fails the
# rules with MESSAGE.
expect_refused() {
  local file=$1 edit=$2 message=$3 out
  cp docker/Dockerfile docker/compose.yaml "$scratch/"
  sed -i -e "$edit" "$scratch/$file"
  cmp -s "docker/$file" "$scratch/$file" && { echo "FAIL: '$edit' changes nothing in $file"; exit 1; }
  if out=$($rules "$scratch/Dockerfile" "$scratch/compose.yaml" CMakeLists.txt); then
    echo "FAIL: $file with '$edit' keeps the rules"; exit 1
  fi
  grep -qF -- "$message" <<< "$out" || { echo "FAIL: '$edit' not reported as '$message':"; echo "$out"; exit 1; }
  echo "ok: $file with '$edit' is refused: $message"
}
expect_refused Dockerfile 's/-DGLEAN_BUILD_TESTS=OFF//' 'does not configure with -DGLEAN_BUILD_TESTS=OFF'
expect_refused Dockerfile 's/libode8/libode8 g++ libgrpc++-dev/' "build-only package 'g++'"
expect_refused Dockerfile 's/libode8/libode8 libgtest-dev/' "build-only package 'libgtest-dev'"
expect_refused Dockerfile '/^USER /d' 'glean-server runs as root'
expect_refused Dockerfile 's/^USER .*/USER 0/' "USER '0' is not a numeric non-root uid"
expect_refused Dockerfile 's|^VOLUME .*|COPY model_repository /srv/glean/model_repository|' \
  'glean-server bakes the models in'
expect_refused Dockerfile '/^HEALTHCHECK.*start-period=30s/,+1d' 'glean-server has no HEALTHCHECK'
expect_refused Dockerfile 's/glean.v1.Simulator/glean.v1.Planner/' 'glean-sim HEALTHCHECK is not'
expect_refused compose.yaml 's/"--host=0.0.0.0", "--insecure", "--drain/"--drain/' \
  'glean-server command lacks --host=0.0.0.0'
expect_refused compose.yaml 's/\["--host=0.0.0.0", "--insecure"\]/["--host=0.0.0.0"]/' \
  'glean-sim command lacks --insecure'
expect_refused compose.yaml 's|model_repository:ro|model_repository|' 'does not mount'
expect_refused compose.yaml 's/private compose network/compose network/' 'private compose network'
