// Model files and training checkpoints: bytes in, model out (and back). Files are written
// atomically.
#ifndef GLEAN_MODELS_IO_MODEL_FILE_H_
#define GLEAN_MODELS_IO_MODEL_FILE_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "models/model.h"
#include "models/training.h"

namespace glean::models {

// Parses and validates a model file: the format tag, the architecture, every weight tensor's
// name, shape and finiteness, and A's shape. A file that does not parse is DATA_LOSS; a file that
// parses but is inconsistent is DATA_LOSS too, naming what is wrong.
absl::StatusOr<Model> ParseModel(absl::string_view bytes);
std::string SerializeModel(const Model& model);

absl::StatusOr<Model> ReadModelFile(absl::string_view path);
absl::Status WriteModelFile(absl::string_view path, const Model& model);

// A checkpoint: the model so far plus the optimiser state, enough to continue bit-identically.
struct Checkpoint {
  Model model;
  TrainingState state;
};
// DATA_LOSS for a checkpoint cut short or altered (its content digest does not match) and for one
// without a digest that lacks a field.
absl::StatusOr<Checkpoint> ParseCheckpoint(absl::string_view bytes);
// The checkpoint's bytes, ending with the digest of the bytes before it.
std::string SerializeCheckpoint(const Model& model, const TrainingState& state);

}  // namespace glean::models

#endif  // GLEAN_MODELS_IO_MODEL_FILE_H_
