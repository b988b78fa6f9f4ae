#!/usr/bin/env bash
# Builds a ThreadSanitizer-instrumented copy of the abseil library that holds absl::Mutex
# (libabsl_synchronization) from Debian's source of the installed version, into DIR for
# LD_LIBRARY_PATH. Debian's libraries are
# not instrumented, so ThreadSanitizer would not see absl::Mutex, which both glean and gRPC lock
# with, and would report every guarded access as a race (docs/reliability.md). Does nothing when
# DIR already holds the build for the installed version.
# Usage: scripts/tsan_abseil.sh DIR
set -euo pipefail
dir=${1:?usage: tsan_abseil.sh DIR}
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
package=$(dpkg-query -W -f='${Package}\n' 'libabsl2*' | head -1)
version=$(dpkg-query -W -f='${Version}' "$package")
stamp="$version synchronization"
if [ -f "$dir/stamp" ] && [ "$(cat "$dir/stamp")" = "$stamp" ]; then
  echo "tsan_abseil: $dir holds abseil $version"
  exit 0
fi
so=${package#libabsl}  # the soname's version, 20220623

# Debian's source, fetched with a private apt configuration (the machine's is left alone).
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/apt/lists/partial" "$work/src"
cat > "$work/apt/src.sources" <<SOURCES
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb-src
URIs: http://deb.debian.org/debian-security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SOURCES
apt_opts=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$work/apt"
          -o "Dir::State::Lists=$work/apt/lists" -o APT::Sandbox::User=root -q)
apt-get "${apt_opts[@]}" update > "$work/apt.log" 2>&1 || { cat "$work/apt.log"; exit 1; }
(cd "$work/src" && apt-get "${apt_opts[@]}" source --download-only "abseil=$version" \
  > "$work/apt.log" 2>&1) || { cat "$work/apt.log"; exit 1; }
# apt checked the files against the signed index; the .dsc signature needs no second check.
(cd "$work/src" && dpkg-source --no-check -x ./*.dsc absl > /dev/null)
src=$work/src/absl

# One shared library per Debian library, with Debian's soname, linked against Debian's others.
build() {  # build NAME SOURCES... -- LIBS...
  local name=$1
  shift
  local sources=()
  while [ "$1" != "--" ]; do sources+=("$src/absl/$1"); shift; done
  shift
  clang++ -std=c++17 -O1 -g -fPIC -fsanitize=thread -shared -I"$src" -L"$dir" \
    "${sources[@]}" -Wl,-soname,"lib$name.so.$so" -o "$dir/lib$name.so.$so" "$@"
}
# Only the mutex: Debian's SpinLock callers are inlined into Debian's other libraries without
# annotations, and an annotated SpinLock under them trips TSan's own consistency check.
build absl_synchronization \
  synchronization/{barrier,blocking_counter,mutex,notification}.cc \
  synchronization/internal/{create_thread_identity,per_thread_sem,waiter}.cc \
  -- -labsl_graphcycles_internal -labsl_stacktrace -labsl_symbolize -labsl_time \
  -labsl_malloc_internal -labsl_base -labsl_spinlock_wait -labsl_raw_logging_internal
echo "$stamp" > "$dir/stamp"
echo "tsan_abseil: abseil $version instrumented in $dir"
