// The one place on the server side that converts between planner.proto messages and the models'
// types. It validates every field of a plan request once.
#ifndef GLEAN_SERVER_PLANNER_PROTO_H_
#define GLEAN_SERVER_PLANNER_PROTO_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "glean/v1/planner.pb.h"
#include "models/planner.h"
#include "server/model_repository.h"

namespace glean::server {

// What a request may ask for; the server's flags set these.
struct PlanLimits {
  int max_iterations = 20000;
  int max_candidates = 1024;
  double max_rate = 1.0;
};

// A validated plan request in the planner's terms.
struct PlanInputs {
  models::VecX<double> initial;
  models::VecX<double> goal;
  models::PlanOptions options;
  bool include_best_plan = false;
};

// Checks every field against the model and the limits: frame sizes, finiteness, the codec range
// of each dim, and the options. INVALID_ARGUMENT names the field, the value and the limit.
absl::Status ValidatePlanRequest(const glean::v1::PlanRequest& request, const models::Model& model,
                                 const PlanLimits& limits, PlanInputs* inputs);

void ModelInfoToProto(const ServedModel& served, const std::vector<int64_t>& versions,
                      glean::v1::ModelInfo* info);

void TrajectoryToProto(const models::Trajectory& trajectory, const models::NetworkSpec& spec,
                       glean::v1::Trajectory* proto);

void PlanResultToProto(const models::PlanResult& result, const models::NetworkSpec& spec,
                       bool with_candidate_plans, glean::v1::PlanResult* proto);

void PlanProgressToProto(const models::PlanProgress& progress, const models::NetworkSpec& spec,
                         glean::v1::PlanProgress* proto);

}  // namespace glean::server

#endif  // GLEAN_SERVER_PLANNER_PROTO_H_
