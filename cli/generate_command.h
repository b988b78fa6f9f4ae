// `glean generate`: prior generation, posterior or target regeneration with a trained model.
#ifndef GLEAN_CLI_GENERATE_COMMAND_H_
#define GLEAN_CLI_GENERATE_COMMAND_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"

namespace glean::cli {

struct GenerateCommand {
  std::string model_path;
  std::string mode = "prior";  // prior | posterior | target
  int sequence = 0;
  int samples = 60;
  uint64_t seed = 0;
  std::string out_path;  // CSV of the generated trajectories (dataset layout); empty: none
};

// Prints, for a 2D model (dims x, y), the left/right goal split.
absl::Status RunGenerate(const GenerateCommand& command);

}  // namespace glean::cli

#endif  // GLEAN_CLI_GENERATE_COMMAND_H_
