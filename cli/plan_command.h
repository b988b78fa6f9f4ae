// `glean plan`: a GLean plan from the first frame of one CSV to the goal in the last frame of
// another, with a local model file or a served model (plan_backend.h); progress on the terminal,
// the plan as CSV.
#ifndef GLEAN_CLI_PLAN_COMMAND_H_
#define GLEAN_CLI_PLAN_COMMAND_H_

#include <atomic>
#include <string>

#include "absl/status/status.h"
#include "cli/plan_backend.h"
#include "client/planner_client.h"

namespace glean::cli {

struct PlanCommand {
  std::string init_csv;  // a trajectory CSV; its first row is the initial frame
  std::string goal_csv;  // a trajectory CSV; its last row gives the goal (the model's goal dims)
  // The plan's options as the flags set them; hold_dims and progress_interval are set from the
  // model when the plan starts.
  client::PlanOptions options;
  std::string hold_dims;  // dim names or indices, comma-separated
  std::string out_csv;    // the plan, T rows of the model's dims; empty: not written
  // Also the result as JSON and a plot beside the CSV (plan.csv: plan.json, plan.svg).
  bool json_and_svg = false;
  const std::atomic<bool>* stop_requested = nullptr;  // set by SIGINT: the plan is cancelled
};

absl::Status RunPlan(const PlanCommand& command, PlanBackend* backend);

}  // namespace glean::cli

#endif  // GLEAN_CLI_PLAN_COMMAND_H_
