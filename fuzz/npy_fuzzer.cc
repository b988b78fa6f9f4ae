// Fuzz target: .npy files (models/npy.h) and the datasets made of them (models/dataset.h),
// checked against a shipped 2D model's codec. An array that parses survives a round trip.
#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "fuzz/dataset_check.h"
#include "fuzz/fuzz_check.h"
#include "models/npy.h"

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  glean::fuzz::DatasetModel();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace m = glean::models;
  const absl::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (absl::StatusOr<m::NpyArray> array = m::ParseNpy(bytes); array.ok()) {
    const std::string serialised = m::SerializeNpy(*array);
    absl::StatusOr<m::NpyArray> again = m::ParseNpy(serialised);
    FUZZ_CHECK(again.ok(), "a parsed array serialises to a file that parses");
    FUZZ_CHECK(again->shape == array->shape, "the round trip keeps the shape");
    FUZZ_CHECK(m::SerializeNpy(*again) == serialised, "the round trip keeps the values");
  }
  glean::fuzz::CheckDataset("fuzz.npy", bytes);
  return 0;
}
