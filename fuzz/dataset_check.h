// The dataset reader (models/dataset.h) on a fuzz input, as a file of a shipped 2D model's
// training data would reach it, shared by the npy and CSV targets.
#ifndef GLEAN_FUZZ_DATASET_CHECK_H_
#define GLEAN_FUZZ_DATASET_CHECK_H_

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "fuzz/fuzz_check.h"
#include "fuzz/shipped_model.h"
#include "models/dataset.h"

namespace glean::fuzz {

// The model whose codec and T the datasets are checked against; loaded once.
inline const models::Model& DatasetModel() {
  static const models::Model& model = ShippedModel("branching_strong");
  return model;
}

// `name` ends in ".npy" or ".csv"; an accepted dataset holds both forms of every sequence.
inline void CheckDataset(absl::string_view name, absl::string_view bytes) {
  const models::Model& model = DatasetModel();
  absl::StatusOr<models::Dataset> dataset =
      models::ParseDataset(name, bytes, model.spec.codec, model.spec.timesteps);
  if (dataset.ok()) {
    FUZZ_CHECK(dataset->raw.size() == dataset->encoded.size(), "both forms of every sequence");
  }
}

}  // namespace glean::fuzz

#endif  // GLEAN_FUZZ_DATASET_CHECK_H_
