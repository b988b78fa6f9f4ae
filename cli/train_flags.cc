// `glean train`: its flags, running the training job of train/train_job.h.
#include <memory>

#include "cli/subcommands.h"
#include "train/train_job.h"

namespace glean::cli {

Subcommand AddTrain(CLI::App* parent) {
  auto c = std::make_shared<train::TrainJob>();
  CLI::App* app = parent->add_subcommand(
      "train", "Train a model from a config, with checkpoints; --resume continues one");
  app->add_option("--config", c->config_path, "the training config (protobuf text format)")
      ->required();
  app->add_option("--out", c->out_dir, "the output directory (model.pb, checkpoint.pb)")
      ->required();
  app->add_flag("--resume", c->resume, "continue from <out>/checkpoint.pb");
  app->add_option("--threads", c->threads,
                  "worker threads (0: all cores); results do not depend on it")
      ->capture_default_str();
  app->add_option("--stop_after_epoch", c->stop_after_epoch,
                  "stop with a checkpoint at this epoch (0: never)")
      ->capture_default_str();
  return {app, [c] {
            c->stop_requested = StopOnSignals();
            return Report(train::RunTrainJob(*c));
          }};
}

}  // namespace glean::cli
