// A training job, as `glean train` and a sweep's trials run one: a config and its data in, the
// epochs with a progress line, checkpoints and resume, and the model file at the end
// (train_outputs.h lays out the output directory).
#ifndef GLEAN_TRAIN_TRAIN_JOB_H_
#define GLEAN_TRAIN_TRAIN_JOB_H_

#include <atomic>
#include <cstdint>
#include <string>

#include "absl/status/status.h"

namespace glean::train {

struct TrainJob {
  std::string config_path;
  std::string out_dir;
  bool resume = false;
  int threads = 0;
  int64_t stop_after_epoch = 0;  // > 0: stop (with a checkpoint) once this epoch is reached
  // Set by a signal handler: stop at once, keeping the state of the last whole epoch in the
  // checkpoint (an epoch interrupted inside is dropped, so that a resume repeats it exactly).
  const std::atomic<bool>* stop_requested = nullptr;
};

// Writes <out>/checkpoint.pb every checkpoint_interval epochs and when stopped (unless it already
// holds the last whole epoch), and at the end
// <out>/model.pb and <out>/config.textproto. CANCELLED when stopped before the last epoch.
absl::Status RunTrainJob(const TrainJob& job);

}  // namespace glean::train

#endif  // GLEAN_TRAIN_TRAIN_JOB_H_
