// `glean train`: trains a model from a config, with progress, checkpoints and resume.
#ifndef GLEAN_CLI_TRAIN_COMMAND_H_
#define GLEAN_CLI_TRAIN_COMMAND_H_

#include <atomic>
#include <cstdint>
#include <string>

#include "absl/status/status.h"

namespace glean::cli {

struct TrainCommand {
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
absl::Status RunTrain(const TrainCommand& command);

}  // namespace glean::cli

#endif  // GLEAN_CLI_TRAIN_COMMAND_H_
