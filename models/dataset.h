// Loading training and test sequences from files, encoded with a model's codec.
#ifndef GLEAN_MODELS_DATASET_H_
#define GLEAN_MODELS_DATASET_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "models/codec.h"
#include "models/eigen_types.h"

namespace glean::models {

// Sequences in both forms: raw [T, D] and softmax-encoded [T, C].
struct Dataset {
  std::vector<Trajectory> raw;
  std::vector<MatR<double>> encoded;
  std::string digest;  // "fnv1a64:<hex>" of the encoded values
};

// Reads a reference .npy (softmax-encoded, shape [S, T, C] or [T, C]) or a raw CSV (either
// layout of csv.h) and returns both forms. Checks the shape against `codec` and `timesteps`,
// that every value is finite, and that encoded groups are probability vectors; raw values must
// lie inside the codec range. Errors name the file, the sequence, the step and the value.
absl::StatusOr<Dataset> LoadDataset(absl::string_view path, const Codec& codec, int timesteps);

// The same from the bytes of a file; `name` ends in ".npy" or ".csv" and appears in errors.
absl::StatusOr<Dataset> ParseDataset(absl::string_view name, absl::string_view bytes,
                                     const Codec& codec, int timesteps);

// A stable 64-bit FNV-1a digest of doubles, as "fnv1a64:<16 hex digits>".
std::string DigestOf(const std::vector<MatR<double>>& sequences);

}  // namespace glean::models

#endif  // GLEAN_MODELS_DATASET_H_
