// `glean plan`: GLean plan generation with a local model file.
#ifndef GLEAN_CLIENT_PLAN_COMMAND_H_
#define GLEAN_CLIENT_PLAN_COMMAND_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"

namespace glean::cli {

struct PlanCommand {
  std::string model_path;
  std::string init_csv;  // a trajectory CSV; its first row is the initial frame
  std::string goal_csv;  // a trajectory CSV; its last row gives the goal (the model's goal dims)
  uint64_t seed = 0;
  int iterations = 0;  // 0: the model's default
  double rate = 0;
  int candidates = 0;
  int hold_frames = 0;    // frames 1..hold_frames also score hold_dims at their initial values
  std::string hold_dims;  // dim names or indices, comma-separated
  int threads = 0;
  std::string out_csv;  // the plan, T rows of the model's dims
};

absl::Status RunPlan(const PlanCommand& command);

}  // namespace glean::cli

#endif  // GLEAN_CLIENT_PLAN_COMMAND_H_
