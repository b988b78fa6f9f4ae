// The command line that runs one trial of a sweep (`glean sweep-trial`), as both backends start
// it: a local child process or a Slurm array task.
#ifndef GLEAN_SWEEP_TRIAL_RUNNER_H_
#define GLEAN_SWEEP_TRIAL_RUNNER_H_

#include <string>
#include <vector>

namespace glean::sweep {

// `glean` sweep-trial --out <dir> --trial <index> --threads <threads>; an index of "-1" is
// replaced by the caller (Slurm passes "$SLURM_ARRAY_TASK_ID" through a shell).
std::vector<std::string> TrialCommand(const std::string& glean, const std::string& dir,
                                      const std::string& index, const std::string& threads);

// Trials of `all` that have no result file yet, in order.
std::vector<int> UnscoredTrials(const std::string& dir, const std::vector<int>& all);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_TRIAL_RUNNER_H_
