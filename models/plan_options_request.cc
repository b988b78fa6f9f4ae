#include "models/plan_options_request.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace glean::models {

absl::StatusOr<PlanOptions> ResolvePlanOptions(const Model& model,
                                               const PlanOptionsRequest& request,
                                               const PlanLimits& limits) {
  PlanOptions p = DefaultPlanOptions(model);
  p.warm_start = request.warm_start.value_or(false);
  const PlanDefaults& defaults = model.plan_defaults;
  if (p.warm_start && defaults.warm_candidates > 0) p.candidates = defaults.warm_candidates;
  if (p.warm_start && defaults.warm_iterations > 0) p.iterations = defaults.warm_iterations;
  // A negative value is kept, for the check to refuse.
  if (request.iterations != 0) p.iterations = request.iterations;
  if (request.rate != 0) p.rate = request.rate;
  if (request.candidates != 0) p.candidates = request.candidates;
  p.seed = request.seed;
  p.progress_interval = request.progress_interval == 0 ? 10 : request.progress_interval;
  p.progress_plan = request.include_best_plan;
  p.all_candidates = request.return_all_candidates;
  p.hold_frames = request.hold_frames;
  p.hold_dims = request.hold_dims;
  p.stop_window = request.stop_window;
  if (request.stop_tolerance != 0) p.stop_tolerance = request.stop_tolerance;
  p.batch_shards = std::min(p.batch_shards, p.candidates);
  if (absl::Status s =
          CheckPlanOptions(p, limits, model.spec.timesteps, model.spec.codec.raw_dims());
      !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("options.", s.message()));
  }
  if (p.warm_start && !HoldsTrainedPlanVariables(model)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.warm_start = true; the ", ModelKindName(model.kind), " model '",
                     model.name, "' holds no trained plan variables to start from"));
  }
  // 0 asks for the default; CheckPlanOptions knows only the value it was given.
  if (request.progress_interval < 0 || request.progress_interval > p.iterations) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.progress_interval = ", request.progress_interval, "; need 0..",
                     p.iterations, " (the iterations; 0: 10)"));
  }
  return p;
}

}  // namespace glean::models
