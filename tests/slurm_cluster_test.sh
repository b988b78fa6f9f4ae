#!/usr/bin/env bash
# scripts/slurm_cluster.sh against the real slurm-wlm and munge: a cluster started in a temporary
# directory runs a 4-task array whose tasks each write their task id (to a file and to
# --output=DIR/%a.out), runs two 1-CPU tasks side by side, reports a task that exits 3 as FAILED
# with ExitCode 3:0 in `scontrol show job` (sacct has no accounting storage to read), stops
# listing a finished job in squeue, and leaves no daemon or job step running after stop.
set -euo pipefail
cluster=$(cd "$(dirname "$0")/.." && pwd)/scripts/slurm_cluster.sh
readonly wait_s=120 # for a job to leave the queue

fail() {
  echo "FAIL: $*"
  exit 1
}

for c in sbatch slurmctld slurmd munged; do
  command -v "$c" > /dev/null || fail "$c is missing: run scripts/setup.sh (slurm-wlm, munge)"
done

dir=$(mktemp -d /tmp/glean-slurm.XXXXXX)
trap '"$cluster" stop "$dir"; rm -rf "$dir"' EXIT
eval "$("$cluster" start "$dir")"
[ "$SLURM_CONF" = "$dir/slurm.conf" ] || fail "start exported SLURM_CONF=$SLURM_CONF"
"$cluster" status "$dir"
mkdir "$dir/out"

# Polls squeue, bounded, until job $1 and all its tasks have left the queue.
wait_gone() {
  local _
  for _ in $(seq $((wait_s * 4))); do
    [ -z "$(squeue -h -j "$1" -o %i)" ] && return 0
    sleep 0.25
  done
  squeue -j "$1"
  fail "job $1 still queued after ${wait_s}s"
}

# The State and ExitCode scontrol shows for job or array task $1, as "STATE EXIT".
state_of() {
  local line
  line=$(scontrol -o show job "$1")
  echo "$(grep -o 'JobState=[A-Z_]*' <<< "$line" | cut -d= -f2)" \
    "$(grep -o ' ExitCode=[0-9:]*' <<< "$line" | cut -d= -f2)"
}

# Four tasks, each writing its id to a file of its own and to its %a.out.
array=$(sbatch --parsable --array=0-3 --output="$dir/out/%a.out" --wrap "
  echo \$SLURM_ARRAY_TASK_ID > $dir/out/task.\$SLURM_ARRAY_TASK_ID
  echo \$SLURM_ARRAY_TASK_ID")
wait_gone "$array"
for t in 0 1 2 3; do
  [ "$(cat "$dir/out/task.$t")" = "$t" ] || fail "task $t wrote '$(cat "$dir/out/task.$t")'"
  [ "$(cat "$dir/out/$t.out")" = "$t" ] || fail "task $t's output is '$(cat "$dir/out/$t.out")'"
  [ "$(state_of "${array}_$t")" = "COMPLETED 0:0" ] ||
    fail "task ${array}_$t: $(state_of "${array}_$t"), expected COMPLETED 0:0"
done
[ "$(find "$dir/out" -type f | wc -l)" -eq 8 ] || fail "expected 8 files in out/: $(ls "$dir/out")"
echo "array $array: 4 tasks completed, each wrote its id"

# Two 1-CPU tasks that each wait (bounded) for the other to have started: both complete only if
# the node runs them at the same time.
meet=$(sbatch --parsable --array=0-1 --output=/dev/null --wrap "
  touch $dir/out/meet.\$SLURM_ARRAY_TASK_ID
  for i in \$(seq 300); do
    [ -e $dir/out/meet.\$((1 - SLURM_ARRAY_TASK_ID)) ] && exit 0
    sleep 0.1
  done
  exit 1")
wait_gone "$meet"
for t in 0 1; do
  [ "$(state_of "${meet}_$t")" = "COMPLETED 0:0" ] ||
    fail "task ${meet}_$t: $(state_of "${meet}_$t"): the two tasks did not run side by side"
done
echo "array $meet: two 1-CPU tasks ran side by side"

# A task that exits 3 beside one that succeeds.
# shellcheck disable=SC2016 # expanded by the task
mixed=$(sbatch --parsable --array=0-1 --output=/dev/null --wrap 'exit $((SLURM_ARRAY_TASK_ID * 3))')
wait_gone "$mixed"
[ "$(state_of "${mixed}_0")" = "COMPLETED 0:0" ] || fail "task ${mixed}_0: $(state_of "${mixed}_0")"
[ "$(state_of "${mixed}_1")" = "FAILED 3:0" ] ||
  fail "task ${mixed}_1: $(state_of "${mixed}_1"), expected FAILED 3:0"
failed_line="JobState=FAILED .* ArrayJobId=$mixed ArrayTaskId=1 .* ExitCode=3:0"
grep -q "$failed_line" "$dir/log/jobcomp.log" || fail "no FAILED ${mixed}_1 in log/jobcomp.log"
echo "array $mixed: the task that exited 3 is FAILED 3:0"

# Without slurmdbd, sacct has nothing to read: the sweep must not depend on it.
if sacct_out=$(sacct -j "$mixed" 2>&1); then fail "sacct succeeded without slurmdbd: $sacct_out"; fi
grep -q "accounting storage is disabled" <<< "$sacct_out" || fail "sacct said: $sacct_out"
echo "sacct: $sacct_out"

"$cluster" stop "$dir"
"$cluster" stop "$dir"
if "$cluster" status "$dir" > /dev/null; then fail "status succeeds after stop"; fi
for p in /proc/[0-9]*; do
  if find "$p/fd" -maxdepth 1 -lname "$dir/*" 2> /dev/null | grep -q .; then
    fail "pid ${p#/proc/} ($(cat "$p/comm" 2> /dev/null)) still holds a file in $dir open"
  fi
done
echo "stop: no process holds a file in $dir"
echo "PASS"
