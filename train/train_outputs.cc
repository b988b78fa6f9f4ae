#include "train/train_outputs.h"

#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"

namespace glean::train {

std::string CheckpointPath(const std::string& out_dir) { return out_dir + "/checkpoint.pb"; }
std::string ModelPath(const std::string& out_dir) { return out_dir + "/model.pb"; }
std::string ConfigPath(const std::string& out_dir) { return out_dir + "/config.textproto"; }

models::Model TrainedModel(const models::TrainConfig& config, const models::Dataset& data,
                           const models::TrainingState& state, const models::EpochLoss& final_loss,
                           double wall_time_s) {
  models::Model m;
  m.name = config.name;
  m.kind = config.kind;
  m.spec = config.spec;
  m.weights.assign(state.weights.data(), state.weights.data() + state.weights.size());
  m.sequences = static_cast<int>(data.encoded.size());
  m.a = state.a;
  m.plan_defaults = config.plan_defaults;
  m.provenance.epochs = state.epoch;
  m.provenance.seed = config.options.seed;
  m.provenance.final_reconstruction = final_loss.reconstruction;
  m.provenance.final_kld = final_loss.complexity;
  m.provenance.dataset_path = config.train_data;
  m.provenance.dataset_digest = data.digest;
  m.provenance.config_text = config.text;
  m.provenance.wall_time_s = wall_time_s;
  m.provenance.glean_version = GLEAN_VERSION;
  return m;
}

absl::StatusOr<models::Checkpoint> ReadResumableCheckpoint(const std::string& path,
                                                           const std::string& config_path,
                                                           const models::TrainConfig& config,
                                                           const models::Dataset& data) {
  GLEAN_ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  auto checkpoint = models::ParseCheckpoint(bytes);
  if (!checkpoint.ok()) {
    return absl::DataLossError(absl::StrCat(path, ": ", checkpoint.status().message()));
  }
  if (checkpoint->model.provenance.config_text != config.text) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, " was written by a different config than ", config_path));
  }
  if (checkpoint->model.provenance.dataset_digest != data.digest) {
    return absl::FailedPreconditionError(absl::StrCat(path, " was trained on other data (",
                                                      checkpoint->model.provenance.dataset_digest,
                                                      ", now ", data.digest, ")"));
  }
  return checkpoint;
}

}  // namespace glean::train
