// What a training job keeps in its output directory: the checkpoint it resumes from, and the
// model file and config it ends with.
//
//   OUT/checkpoint.pb     every checkpoint_interval epochs, when stopped, and at the end
//   OUT/model.pb          the trained model (written last: its presence means trained)
//   OUT/config.textproto  the config that trained it, as given
#ifndef GLEAN_TRAIN_TRAIN_OUTPUTS_H_
#define GLEAN_TRAIN_TRAIN_OUTPUTS_H_

#include <string>

#include "absl/status/statusor.h"
#include "models/dataset.h"
#include "models/io/model_file.h"
#include "models/io/train_config.h"
#include "models/training.h"

namespace glean::train {

std::string CheckpointPath(const std::string& out_dir);
std::string ModelPath(const std::string& out_dir);
std::string ConfigPath(const std::string& out_dir);

// The model of `state` trained by `config` on `data`, with its provenance; `final_loss` is the
// loss of its last epoch.
models::Model TrainedModel(const models::TrainConfig& config, const models::Dataset& data,
                           const models::TrainingState& state, const models::EpochLoss& final_loss,
                           double wall_time_s);

// The checkpoint at `path`, if it is whole (DATA_LOSS) and was written by this config on this
// data (FAILED_PRECONDITION).
absl::StatusOr<models::Checkpoint> ReadResumableCheckpoint(const std::string& path,
                                                           const std::string& config_path,
                                                           const models::TrainConfig& config,
                                                           const models::Dataset& data);

}  // namespace glean::train

#endif  // GLEAN_TRAIN_TRAIN_OUTPUTS_H_
