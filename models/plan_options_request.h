// The plan options a request asks for, resolved and checked in one place: glean-server resolves
// a served plan's options and a control session's first plan here, and `glean plan` a local
// plan's, so a bad value is refused with the same words wherever the plan runs.
#ifndef GLEAN_MODELS_PLAN_OPTIONS_REQUEST_H_
#define GLEAN_MODELS_PLAN_OPTIONS_REQUEST_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "models/model.h"
#include "models/plan.h"

namespace glean::models {

// glean.v1.PlanOptions in the models' terms, field for field: what a request sets, 0 asking for
// the model's default (progress_interval 0: every 10 iterations). A value type.
struct PlanOptionsRequest {
  int iterations = 0;
  double rate = 0;
  int candidates = 0;
  uint64_t seed = 0;
  int progress_interval = 0;
  bool include_best_plan = false;
  bool return_all_candidates = false;
  int hold_frames = 0;
  std::vector<int> hold_dims;
  // Unset: cold for a plan, and for a control session WarmStartsByDefault (the caller says
  // which; ResolvePlanOptions reads unset as cold).
  std::optional<bool> warm_start;
  int stop_window = 0;
  double stop_tolerance = 0;  // 0: StopRule's default
};

// The model's defaults (DefaultPlanOptions; warm-started, the model's warm_candidates and
// warm_iterations where it carries them) with every field `request` sets in their place,
// checked against `limits` and the model (CheckPlanOptions), progress_interval against the
// iterations, and warm_start against what the model holds (an FM model holds no trained A).
// INVALID_ARGUMENT names the field as glean.v1.PlanRequest carries it, the value and the range:
// "options.iterations = -5; need 1..20000".
absl::StatusOr<PlanOptions> ResolvePlanOptions(const Model& model,
                                               const PlanOptionsRequest& request,
                                               const PlanLimits& limits);

}  // namespace glean::models

#endif  // GLEAN_MODELS_PLAN_OPTIONS_REQUEST_H_
