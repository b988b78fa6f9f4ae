// The server side's conversion between planner.proto messages and the models' types. Frames and
// plan options are checked by the models' own checks (models::CheckRawFrame,
// models::ResolvePlanOptions), which name the wire field, so a local plan is refused in the same
// words; this file checks the fields only a served session has.
#ifndef GLEAN_SERVER_PLANNER_PROTO_H_
#define GLEAN_SERVER_PLANNER_PROTO_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "glean/v1/planner.pb.h"
#include "models/input_limits.h"
#include "models/online_planner.h"
#include "models/plan.h"
#include "models/plan_options_request.h"
#include "server/model_repository.h"

namespace glean::server {

// The largest message glean-server receives (gRPC's max receive message size; larger ones end
// RESOURCE_EXHAUSTED before any service sees them). The largest a valid call sends, a PlanRequest
// or a ControlStart, holds three lists of at most kMaxRawDims numbers (a frame, a goal, hold_dims)
// of at most 10 bytes each, and a model name (a directory name, <= 255 bytes) and scalar options:
// about 31 KiB. The rest is room, so that a request with one oversized field (a 120 KB model name)
// still reaches validation and gets the error naming that field.
inline constexpr int kMaxRequestBytes = 256 << 10;
static_assert(3 * models::kMaxRawDims * 10 + 4096 <= kMaxRequestBytes / 4,
              "a valid plan request must fit with room");

// A validated plan request in the planner's terms.
struct PlanInputs {
  models::VecX<double> initial;
  models::VecX<double> goal;
  models::PlanOptions options;
  models::PlanLimits limits;  // what the options were checked against
};

// A PlanOptions message in the models' terms, unchecked: the one conversion of the wire's plan
// options, for a PlanRequest's and a ControlStart's.
models::PlanOptionsRequest PlanOptionsFromProto(const glean::v1::PlanOptions& proto);

// Checks every field against the model and the limits: the frames (models::CheckRawFrame) and
// the options (models::ResolvePlanOptions with `limits`, the server's flags). INVALID_ARGUMENT
// names the field, the value and the limit.
absl::Status ValidatePlanRequest(const glean::v1::PlanRequest& request, const models::Model& model,
                                 const models::PlanLimits& limits, PlanInputs* inputs);

// A validated ControlStart in the online planner's terms.
struct ControlInputs {
  models::VecX<double> first_frame;
  models::VecX<double> goal;
  models::OnlinePlanOptions options;
  models::PlanLimits limits;  // what the options were checked against
  int commands_ahead = 1;
  bool include_plan = false;
  absl::Duration step_deadline = absl::ZeroDuration();  // zero: none
};

// Checks every field of a session's start as ValidatePlanRequest does ("start.first_frame",
// "start.goal", "start.options.hold_frames = 40; need 0..28 ..."; return_all_candidates is
// refused), and the step options with models::CheckOnlinePlanOptions against `limits`
// ("start.goal_weight = -1; need (0, 1000]"). Options left at 0 (decode_posterior_mean: unset)
// take models::OnlinePlanOptions' defaults, step_iterations the model's plan defaults'.
absl::Status ValidateControlStart(const glean::v1::ControlStart& start, const models::Model& model,
                                  const models::PlanLimits& limits, ControlInputs* inputs);

// The values of an observation: every dim, finite, inside the codec range
// ("observation.values[4] (y) = nan is not finite"). The frame index is the session's to check.
absl::Status ValidateObservationValues(const glean::v1::ControlObservation& observation,
                                       const models::Model& model, models::VecX<double>* frame);

// One online step as the client sees it: the step's commands for frames t+1..t+commands_ahead
// (models::OnlineStep::commands), the whole plan when asked, and the step's figures. The caller
// sets step_time_s and deadline_missed.
void ControlStepToProto(const models::OnlineStep& step, const models::NetworkSpec& spec,
                        int commands_ahead, bool include_plan, glean::v1::ControlStep* proto);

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
