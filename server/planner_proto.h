// The one place on the server side that converts between planner.proto messages and the models'
// types. It validates every field of a plan request once.
#ifndef GLEAN_SERVER_PLANNER_PROTO_H_
#define GLEAN_SERVER_PLANNER_PROTO_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "glean/v1/planner.pb.h"
#include "models/plan.h"
#include "server/model_repository.h"

namespace glean::server {

// A validated plan request in the planner's terms.
struct PlanInputs {
  models::VecX<double> initial;
  models::VecX<double> goal;
  models::PlanOptions options;
  models::PlanLimits limits;  // what the options were checked against
};

// Checks every field against the model and the limits: frame sizes, finiteness, the codec range
// of each dim, and the options (models::CheckPlanOptions with `limits`, the server's flags).
// INVALID_ARGUMENT names the field, the value and the limit.
absl::Status ValidatePlanRequest(const glean::v1::PlanRequest& request, const models::Model& model,
                                 const models::PlanLimits& limits, PlanInputs* inputs);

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
