// The Slurm backend of `glean sweep`: one `sbatch --array` job over the trials still to run,
// each array task running `glean sweep-trial`; the sweep waits with squeue and reports failed
// tasks by id with their state (sacct where accounting runs, else scontrol) and their log.
//
// The sweep directory and the glean binary must be at the same paths on the compute nodes (a
// shared file system), as on any cluster where jobs read their inputs in place.
#ifndef GLEAN_SWEEP_SLURM_BACKEND_H_
#define GLEAN_SWEEP_SLURM_BACKEND_H_

#include <atomic>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace glean::sweep {

struct SlurmOptions {
  std::string glean;      // the glean binary, absolute
  std::string partition;  // --partition; empty: the cluster's default
  std::string time;       // --time per task; empty: the partition's default
  int cpus_per_task = 1;  // --cpus-per-task, and the trial's training threads
  // More sbatch options as given (--account=lab, --mem=4G, --qos=...); not the ones the backend
  // sets itself (CheckSbatchArgs).
  std::vector<std::string> sbatch_args;
  absl::Duration poll = absl::Seconds(5);
  absl::Duration timeout = absl::ZeroDuration();      // waiting longer cancels the job; 0: no limit
  const std::atomic<bool>* stop_requested = nullptr;  // scancels the job
};

// Submits `trials` of the sweep in `dir` (absolute) as one array job and waits for it. Each task
// logs to trials/<i>/slurm-<job>_<i>.out; DIR/slurm/jobs.tsv records every submission.
absl::Status RunTrialsOnSlurm(const std::string& dir, const std::string& sweep_id,
                              const std::vector<int>& trials, const SlurmOptions& options);

// The sbatch argv for `trials` (the script is the last argument).
std::vector<std::string> SbatchCommand(const std::string& dir, const std::string& sweep_id,
                                       const std::vector<int>& trials, const SlurmOptions& options,
                                       const std::string& script);

// INVALID_ARGUMENT naming the option when `args` holds one the backend sets itself (--array,
// --output, --error, --parsable, --chdir, --wrap) or one that is not an option.
absl::Status CheckSbatchArgs(const std::vector<std::string>& args);

// "0-3,5,7-8" for {0, 1, 2, 3, 5, 7, 8}.
std::string ArraySpec(const std::vector<int>& trials);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_SLURM_BACKEND_H_
