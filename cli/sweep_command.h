// `glean sweep`: trains a network per trial of a meta-prior sweep (locally or as a Slurm array
// job), scores each on the validation split, picks the winner, writes the report and optionally
// installs the winner. Each trial is a `glean sweep-trial` (sweep/trial_job.h) that a backend
// starts.
#ifndef GLEAN_CLI_SWEEP_COMMAND_H_
#define GLEAN_CLI_SWEEP_COMMAND_H_

#include <atomic>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace glean::cli {

struct SweepCommand {
  std::string config_path;
  std::string out_dir;
  std::string backend = "local";  // "local" or "slurm"
  bool resume = false;
  std::string sim_address;      // glean-sim, for 17-dim models
  std::string install;          // REPO/NAME; empty: no install
  bool refit = false;           // train the winner's setting again on all the data; install that
  int jobs = 0;                 // local: trials at a time (0: the cores)
  std::string partition, time;  // slurm: passed to sbatch
  int cpus_per_task = 1;
  std::vector<std::string> sbatch_args;  // more sbatch options, as given
  absl::Duration poll = absl::Seconds(5);
  absl::Duration timeout = absl::ZeroDuration();
  const std::atomic<bool>* stop_requested = nullptr;
};

absl::Status RunSweep(const SweepCommand& command);

}  // namespace glean::cli

#endif  // GLEAN_CLI_SWEEP_COMMAND_H_
