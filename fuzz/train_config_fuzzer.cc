// Fuzz target: training configs in protobuf text format (models/io/train_config.h). A config the
// parser accepts states a network inside the input limits and a positive number of epochs.
#include <cstddef>
#include <cstdint>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "fuzz/fuzz_check.h"
#include "fuzz/shipped_model.h"
#include "models/io/train_config.h"
#include "models/network_spec.h"

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  glean::fuzz::SilenceProtobufLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace m = glean::models;
  const absl::string_view text(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<m::TrainConfig> config = m::ParseTrainConfig(text, "/configs");
  if (!config.ok()) return 0;
  FUZZ_CHECK(config->spec.Validate(config->kind).ok(), "an accepted config has a valid network");
  FUZZ_CHECK(config->epochs > 0, "an accepted config trains for at least one epoch");
  FUZZ_CHECK(!config->train_data.empty(), "an accepted config names its data");
  return 0;
}
