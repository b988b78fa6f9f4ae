// Reading and writing NumPy .npy files (format 1.0-3.0) of little-endian float64 in C order,
// the only kind the reference datasets use.
#ifndef GLEAN_MODELS_NPY_H_
#define GLEAN_MODELS_NPY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace glean::models {

struct NpyArray {
  std::vector<int64_t> shape;
  std::vector<double> values;  // C order
};

// Parses the bytes of a .npy file. Rejects, with an error naming what is wrong: a bad magic or
// version, a malformed header dict, any dtype but '<f8', Fortran order, an absurd shape, and a
// payload shorter or longer than the shape implies.
absl::StatusOr<NpyArray> ParseNpy(absl::string_view bytes);

// The bytes of a version 1.0 .npy file holding `array` as '<f8'.
std::string SerializeNpy(const NpyArray& array);

}  // namespace glean::models

#endif  // GLEAN_MODELS_NPY_H_
