// Fuzz target: the simulator's request validation (sim/service/simulator_proto.h). The bytes are
// read as an ExecutePlanRequest and as an EpisodeStart, checked with glean-sim's default
// options. What passes is what the simulator may run: a scene on the table and a plan of the
// episode's frames inside the joint limits.
#include <cstddef>
#include <cstdint>

#include "absl/status/statusor.h"
#include "fuzz/fuzz_check.h"
#include "fuzz/protobuf_logs.h"
#include "glean/v1/simulator.pb.h"
#include "sim/arm_model.h"
#include "sim/episode.h"
#include "sim/service/simulator_proto.h"
#include "sim/stepped_episode.h"

namespace {
const glean::sim::ArmModel* arm = nullptr;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  glean::fuzz::SilenceProtobufLogs();
  arm = new glean::sim::ArmModel();  // lives for the whole run
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace s = glean::sim;
  const s::EpisodeOptions defaults;
  glean::v1::ExecutePlanRequest request;
  if (request.ParseFromArray(data, static_cast<int>(size))) {
    absl::StatusOr<s::ExecuteInputs> in = s::ValidateExecutePlanRequest(*arm, request, defaults);
    if (in.ok()) {
      FUZZ_CHECK(s::ValidateEpisodeOptions(in->options).ok(), "the options are valid");
      FUZZ_CHECK(s::ValidatePlan(*arm, in->plan, in->options).ok(), "the plan is valid");
    }
  }
  glean::v1::EpisodeStart start;
  if (start.ParseFromArray(data, static_cast<int>(size))) {
    s::Proprioception first;
    absl::StatusOr<s::EpisodeOptions> options =
        s::EpisodeStartFromProto(*arm, start, defaults, &first);
    if (options.ok()) {
      FUZZ_CHECK(s::ValidateEpisodeOptions(*options).ok(), "the options are valid");
      FUZZ_CHECK(first.allFinite(), "the first command is finite");
    }
  }
  return 0;
}
