#include "models/plan_request.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace glean::models {

PlanOptions ApplyRequestedOptions(const Model& model, int iterations, double rate, int candidates,
                                  uint64_t seed, int progress_interval) {
  PlanOptions p = DefaultPlanOptions(model);
  if (iterations != 0) p.iterations = iterations;
  if (rate != 0) p.rate = rate;
  if (candidates != 0) p.candidates = candidates;
  p.progress_interval = progress_interval == 0 ? 10 : progress_interval;
  p.seed = seed;
  p.batch_shards = std::min(p.batch_shards, p.candidates);
  return p;
}

absl::Status CheckProgressInterval(const char* field, int requested, int iterations) {
  // 0 asks for the default; CheckPlanOptions knows only the value it was given.
  if (requested < 0 || requested > iterations) {
    return absl::InvalidArgumentError(absl::StrCat(field, " = ", requested, "; need 0..",
                                                   iterations, " (the iterations; 0: 10)"));
  }
  return absl::OkStatus();
}

absl::StatusOr<PlanOptions> RequestedPlanOptions(const Model& model,
                                                 const RequestedOptions& requested,
                                                 const PlanLimits& limits) {
  PlanOptions p =
      ApplyRequestedOptions(model, requested.iterations, requested.rate, requested.candidates,
                            requested.seed, requested.progress_interval);
  p.hold_frames = requested.hold_frames;
  p.hold_dims = requested.hold_dims;
  if (absl::Status s =
          CheckPlanOptions(p, limits, model.spec.timesteps, model.spec.codec.raw_dims());
      !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("options.", s.message()));
  }
  if (absl::Status s = CheckProgressInterval("options.progress_interval",
                                             requested.progress_interval, p.iterations);
      !s.ok()) {
    return s;
  }
  return p;
}

}  // namespace glean::models
