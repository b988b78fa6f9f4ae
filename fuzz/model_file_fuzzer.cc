// Fuzz target: model files and training checkpoints (models/io/model_file.h), the bytes a
// repository directory or `glean train --resume` hands the parser. What parses must survive a
// round trip: serialised again, it parses to the same weights.
#include <cstddef>
#include <cstdint>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "fuzz/fuzz_check.h"
#include "fuzz/shipped_model.h"
#include "models/io/model_file.h"

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  glean::fuzz::SilenceProtobufLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace m = glean::models;
  const absl::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (absl::StatusOr<m::Model> model = m::ParseModel(bytes); model.ok()) {
    absl::StatusOr<m::Model> again = m::ParseModel(m::SerializeModel(*model));
    FUZZ_CHECK(again.ok(), "a parsed model serialises to a file that parses");
    FUZZ_CHECK(again->weights == model->weights, "the round trip keeps the weights");
  }
  if (absl::StatusOr<m::Checkpoint> checkpoint = m::ParseCheckpoint(bytes); checkpoint.ok()) {
    absl::StatusOr<m::Checkpoint> again =
        m::ParseCheckpoint(m::SerializeCheckpoint(checkpoint->model, checkpoint->state));
    FUZZ_CHECK(again.ok(), "a parsed checkpoint serialises to a file that parses");
    FUZZ_CHECK(again->model.weights == checkpoint->model.weights,
               "the round trip keeps the weights");
  }
  return 0;
}
