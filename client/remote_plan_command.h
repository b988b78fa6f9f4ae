// `glean plan --server`: a GLean plan from a running glean-server, streamed to the terminal and
// written as CSV, JSON and an SVG plot.
#ifndef GLEAN_CLIENT_REMOTE_PLAN_COMMAND_H_
#define GLEAN_CLIENT_REMOTE_PLAN_COMMAND_H_

#include <atomic>
#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace glean::cli {

struct RemotePlanCommand {
  std::string server;    // host:port
  std::string model;     // the served model's name
  int64_t version = 0;   // 0: the highest
  std::string init_csv;  // a trajectory CSV; its first row is the initial frame
  std::string goal_csv;  // a trajectory CSV; its last row gives the goal (the model's goal dims)
  uint64_t seed = 0;
  int iterations = 0;  // 0: the model's default
  double rate = 0;
  int candidates = 0;
  int hold_frames = 0;    // frames 1..hold_frames also score hold_dims at their initial values
  std::string hold_dims;  // dim names or indices, comma-separated
  // The plan as CSV; the JSON and the SVG go beside it (plan.csv: plan.json, plan.svg).
  std::string out_csv = "plan.csv";
  absl::Duration deadline = absl::Minutes(10);
  const std::atomic<bool>* stop_requested = nullptr;  // set by SIGINT: the plan is cancelled
};

absl::Status RunRemotePlan(const RemotePlanCommand& command);

}  // namespace glean::cli

#endif  // GLEAN_CLIENT_REMOTE_PLAN_COMMAND_H_
