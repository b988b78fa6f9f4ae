#!/usr/bin/env bash
# The tests under the sanitizers (docs/reliability.md), each in its own build tree (clang):
#  asan-ubsan  every test with AddressSanitizer, LeakSanitizer and UndefinedBehaviorSanitizer,
#              the fuzz targets replaying their seeds and regression inputs among them, then
#              FUZZ_SECONDS (default 20) of fuzzing per target;
#  tsan        the threaded tests under ThreadSanitizer: the work queue and the thread pool, the
#              planner's shards, the gRPC server, and glean-server and glean-sim on loopback.
# Every process writes its sanitizer reports to build-<preset>/sanitizer-reports/, the daemons
# the tests start included; any report there fails the run, as does any failing test.
# Usage: scripts/sanitize.sh [asan-ubsan] [tsan]   (default: both)
set -euo pipefail
cd "$(dirname "$0")/.."
presets=("$@")
[ ${#presets[@]} -gt 0 ] || presets=(asan-ubsan tsan)

# The threaded tests, by GoogleTest suite.
tsan_suites='WorkQueueTest|ThreadPoolTest|PlannerTest|GrpcServerTest|DrainTest|StopSignalsTest'
tsan_suites+='|ServerTest|ClientLibraryTest|ControlTest|SimServiceTest|ConcurrencyTest'
tsan_suites+='|PlannerDaemonTest|ModelRepositoryTest'
tsan_targets=(base_test planner_test rpc_test server_plan_test server_requests_test
              server_limits_test server_lifecycle_test server_unit_test control_test
              control_test_client glean sim_service_test sim_test glean-server glean-sim)

# Fails when a sanitizer wrote a report; prints the first lines of each.
check_reports() {
  local reports=$1 found=0
  for f in "$reports"/*; do
    [ -e "$f" ] || continue
    found=$((found + 1))
    echo "== sanitizer report $f"
    head -60 "$f"
  done
  if [ "$found" -ne 0 ]; then
    echo "sanitize: $found sanitizer report(s) in $reports"
    return 1
  fi
}

for preset in "${presets[@]}"; do
  tree=build-$preset
  reports=$PWD/$tree/sanitizer-reports
  start=$(date +%s)
  cmake --preset "$preset" > /dev/null
  case $preset in
    asan-ubsan)
      cmake --build --preset "$preset"
      rm -rf "$reports" && mkdir -p "$reports"
      # A report goes to its own file per process; abort makes the process fail visibly too.
      export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:log_path=$reports/asan"
      export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$reports/ubsan"
      export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp"
      # The reports are printed even when tests failed: they say why.
      status=0
      ctest --test-dir "$tree" --output-on-failure -j 2 || status=$?
      check_reports "$reports"
      [ "$status" -eq 0 ] || exit "$status"
      bash scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
      check_reports "$reports"
      unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
      ;;
    tsan)
      cmake --build --preset "$preset" --target "${tsan_targets[@]}"
      bash scripts/tsan_abseil.sh "$tree/tsan-abseil"
      rm -rf "$reports" && mkdir -p "$reports"
      export LD_LIBRARY_PATH="$PWD/$tree/tsan-abseil${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
      # Every race is collected (halt_on_error=0), and a process that saw one exits 66.
      export TSAN_OPTIONS="halt_on_error=0:exitcode=66:second_deadlock_stack=1:log_path=$reports/tsan:suppressions=$PWD/scripts/tsan.supp"
      status=0
      ctest --test-dir "$tree" --output-on-failure -j 2 -R "^($tsan_suites)\\." || status=$?
      check_reports "$reports"
      [ "$status" -eq 0 ] || exit "$status"
      unset LD_LIBRARY_PATH TSAN_OPTIONS
      ;;
    *)
      echo "sanitize: no preset '$preset' (asan-ubsan, tsan)" >&2
      exit 2
      ;;
  esac
  echo "sanitize: $preset passed in $(( $(date +%s) - start )) s"
done
