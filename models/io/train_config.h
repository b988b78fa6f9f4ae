// Training configs in protobuf text format (message glean.v1.TrainConfig).
#ifndef GLEAN_MODELS_IO_TRAIN_CONFIG_H_
#define GLEAN_MODELS_IO_TRAIN_CONFIG_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "models/model.h"
#include "models/training.h"

namespace glean::models {

struct TrainConfig {
  std::string name;
  ModelKind kind = ModelKind::kGlean;
  NetworkSpec spec;
  TrainOptions options;
  int64_t epochs = 0;
  int64_t checkpoint_interval = 0;
  int64_t progress_interval = 100;
  std::string train_data;  // resolved against the config's directory
  PlanDefaults plan_defaults;
  std::string text;  // the config as given
};

// Parses and validates; errors name the field and the value. `base_dir` resolves a relative
// train_data path.
absl::StatusOr<TrainConfig> ParseTrainConfig(absl::string_view text, absl::string_view base_dir);
absl::StatusOr<TrainConfig> ReadTrainConfig(absl::string_view path);

}  // namespace glean::models

#endif  // GLEAN_MODELS_IO_TRAIN_CONFIG_H_
