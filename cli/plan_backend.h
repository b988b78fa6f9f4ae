// What `glean plan` plans with: a model file in this process or a model served by glean-server.
// Both speak the client library's vocabulary (raw units, options left at 0 take the model's
// defaults), so the command reads its inputs, shows progress and writes its files once.
#ifndef GLEAN_CLI_PLAN_BACKEND_H_
#define GLEAN_CLI_PLAN_BACKEND_H_

#include <string>

#include "absl/status/statusor.h"
#include "client/planner_client.h"

namespace glean::cli {

// One model to plan with. Implementations are owned by the command that runs the plan; not
// thread-safe.
class PlanBackend {
 public:
  virtual ~PlanBackend() = default;

  // The model: its dims (name, unit, codec range), goal dims (every dim when it names none) and
  // plan defaults.
  virtual const client::ModelInfo& model() const = 0;

  // One plan. `request.model` and `request.version` are ignored (the backend's model plans);
  // `progress` returning false cancels the plan (CANCELLED).
  virtual absl::StatusOr<client::PlanResult> Plan(const client::PlanRequest& request,
                                                  const client::ProgressCallback& progress) = 0;

  // The summary line printed after a plan (no newline).
  virtual std::string Summary(const client::PlanRequest& request,
                              const client::PlanResult& result) const = 0;
};

}  // namespace glean::cli

#endif  // GLEAN_CLI_PLAN_BACKEND_H_
