// The plan options a request asks for, built and checked in one place: glean-server builds a
// served plan's options here and `glean plan` a local plan's, so a bad value is refused with the
// same words wherever the plan runs.
#ifndef GLEAN_MODELS_PLAN_REQUEST_H_
#define GLEAN_MODELS_PLAN_REQUEST_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "models/model.h"
#include "models/plan.h"

namespace glean::models {

// What a request sets; 0 asks for the model's default (progress_interval 0: every 10 iterations).
struct RequestedOptions {
  int iterations = 0;
  double rate = 0;
  int candidates = 0;
  uint64_t seed = 0;
  int progress_interval = 0;
  int hold_frames = 0;
  std::vector<int> hold_dims;
};

// The model's defaults (DefaultPlanOptions) with each of iterations, rate and candidates that
// `requested` sets (non-zero) in their place: a negative value is kept, for the check to refuse.
// Not checked; the online planner's first step starts from these and checks its own way.
PlanOptions ApplyRequestedOptions(const Model& model, int iterations, double rate, int candidates,
                                  uint64_t seed, int progress_interval);

// ApplyRequestedOptions with the hold fields, checked against `limits` and the model
// (CheckPlanOptions) and progress_interval against the iterations. INVALID_ARGUMENT names the
// field as a PlanRequest carries it, the value and the range: "options.iterations = -5; need
// 1..20000".
absl::StatusOr<PlanOptions> RequestedPlanOptions(const Model& model,
                                                 const RequestedOptions& requested,
                                                 const PlanLimits& limits);

// progress_interval 0..iterations (0 asks for the default), the error naming `field`.
absl::Status CheckProgressInterval(const char* field, int requested, int iterations);

}  // namespace glean::models

#endif  // GLEAN_MODELS_PLAN_REQUEST_H_
