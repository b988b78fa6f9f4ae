// The files `glean plan --server` writes beside the plan's CSV: the result as JSON (plan.json)
// and an SVG plot of the plan against its initial frame and goal (plan.svg).
#ifndef GLEAN_CLI_PLAN_FILES_H_
#define GLEAN_CLI_PLAN_FILES_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/planner_client.h"

namespace glean::cli {

// Every field of the result, the plan as one array per step.
absl::StatusOr<std::string> PlanJson(const client::PlanResult& result);

// One panel per dim over time, the initial value marked at the first step and the goal's at the
// last; for a 2D model also the path in the plane. `initial` holds every dim, `goal` the model's
// goal dims.
std::string PlanSvg(const client::ModelInfo& info, const client::PlanResult& result,
                    const std::vector<double>& initial, const std::vector<double>& goal);

}  // namespace glean::cli

#endif  // GLEAN_CLI_PLAN_FILES_H_
