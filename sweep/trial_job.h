// One trial of a sweep, as `glean sweep-trial` runs it for both backends: the trial's training
// job (resuming its checkpoint), then its score on the validation split.
#ifndef GLEAN_SWEEP_TRIAL_JOB_H_
#define GLEAN_SWEEP_TRIAL_JOB_H_

#include <atomic>
#include <string>

#include "absl/status/status.h"

namespace glean::sweep {

struct TrialJob {
  std::string dir;  // the sweep's directory, laid out by PrepareSweep
  int trial = 0;
  int threads = 0;  // training and planning threads (0: the cores)
  const std::atomic<bool>* stop_requested = nullptr;  // as TrainJob's
};

// Trains trial `trial` (resuming its checkpoint), scores it and writes its result; a trial with
// a result already does nothing.
absl::Status RunTrialJob(const TrialJob& job);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_TRIAL_JOB_H_
