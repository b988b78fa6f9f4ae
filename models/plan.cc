#include "models/plan.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "models/autoregressive_planner.h"
#include "models/plan_frames.h"
#include "models/plan_loop.h"
#include "models/pvrnn_planner.h"

namespace glean::models {
namespace {

absl::Status CheckHoldOptions(const PlanOptions& o, int timesteps, int dims) {
  if (o.hold_frames < 0 || o.hold_frames > timesteps - 2) {
    return absl::InvalidArgumentError(absl::StrCat("hold_frames = ", o.hold_frames, "; need 0..",
                                                   timesteps - 2,
                                                   " (the frames between the first and the last)"));
  }
  if (o.hold_frames == 0) return absl::OkStatus();
  if (o.hold_dims.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "hold_dims is empty; hold_frames = ", o.hold_frames, " needs the dims to hold"));
  }
  std::vector<bool> seen(std::max(dims, 0), false);
  for (size_t i = 0; i < o.hold_dims.size(); ++i) {
    const int d = o.hold_dims[i];
    if (d < 0 || d >= dims) {
      return absl::InvalidArgumentError(
          absl::StrCat("hold_dims[", i, "] = ", d, "; need 0..", dims - 1, " (the model's dims)"));
    }
    if (seen[d]) {
      return absl::InvalidArgumentError(
          absl::StrCat("hold_dims[", i, "] = ", d, " is given twice"));
    }
    seen[d] = true;
  }
  return absl::OkStatus();
}

}  // namespace

const char* StopReasonName(StopReason reason) {
  return reason == StopReason::kConverged ? "converged" : "iterations";
}

absl::Status CheckPlanOptions(const PlanOptions& o, const PlanLimits& limits, int timesteps,
                              int dims) {
  if (o.iterations < 1 || o.iterations > limits.max_iterations) {
    return absl::InvalidArgumentError(
        absl::StrCat("iterations = ", o.iterations, "; need 1..", limits.max_iterations));
  }
  if (!(o.rate > 0 && o.rate <= limits.max_rate)) {
    return absl::InvalidArgumentError(
        absl::StrCat("rate = ", o.rate, "; need (0, ", limits.max_rate, "]"));
  }
  if (o.candidates < 1 || o.candidates > limits.max_candidates) {
    return absl::InvalidArgumentError(
        absl::StrCat("candidates = ", o.candidates, "; need 1..", limits.max_candidates));
  }
  if (o.progress_interval < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("progress_interval = ", o.progress_interval, "; need >= 1"));
  }
  if (o.batch_shards < 1 || o.batch_shards > o.candidates) {
    return absl::InvalidArgumentError(absl::StrCat("batch_shards = ", o.batch_shards, "; need 1..",
                                                   o.candidates, " (the candidates)"));
  }
  if (o.stop_window < 0 || o.stop_window > o.iterations) {
    return absl::InvalidArgumentError(absl::StrCat("stop_window = ", o.stop_window, "; need 0..",
                                                   o.iterations,
                                                   " (the iterations; 0: no early stop)"));
  }
  if (!(o.stop_tolerance >= 0 && o.stop_tolerance < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("stop_tolerance = ", o.stop_tolerance, "; need [0, 1)"));
  }
  return CheckHoldOptions(o, timesteps, dims);
}

absl::Status CheckPlanDefaults(const PlanDefaults& defaults) {
  PlanOptions o;
  o.iterations = defaults.iterations;
  o.rate = defaults.rate;
  o.candidates = defaults.candidates;
  o.batch_shards = 1;  // not a default a model carries
  absl::Status s = CheckPlanOptions(o, PlanLimits(), 2, 1);
  const int max_iterations = PlanLimits().max_iterations;
  if (s.ok() && (defaults.step_iterations < 1 || defaults.step_iterations > max_iterations)) {
    s = absl::InvalidArgumentError(
        absl::StrCat("step_iterations = ", defaults.step_iterations, "; need 1..", max_iterations));
  }
  const int max_candidates = PlanLimits().max_candidates;
  if (s.ok() && (defaults.warm_candidates < 0 || defaults.warm_candidates > max_candidates)) {
    s = absl::InvalidArgumentError(absl::StrCat("warm_candidates = ", defaults.warm_candidates,
                                                "; need 0..", max_candidates, " (0: candidates)"));
  }
  if (s.ok() && (defaults.warm_iterations < 0 || defaults.warm_iterations > max_iterations)) {
    s = absl::InvalidArgumentError(absl::StrCat("warm_iterations = ", defaults.warm_iterations,
                                                "; need 0..", max_iterations, " (0: iterations)"));
  }
  if (s.ok()) return s;
  return absl::InvalidArgumentError(absl::StrCat("plan_defaults.", s.message()));
}

PlanOptions DefaultPlanOptions(const Model& model) {
  PlanOptions o;
  o.iterations = model.plan_defaults.iterations;
  o.rate = model.plan_defaults.rate;
  o.candidates = model.plan_defaults.candidates;
  return o;
}

bool HoldsTrainedPlanVariables(const Model& model) {
  return model.kind != ModelKind::kFm && !model.a.empty() && model.sequences > 0;
}

bool WarmStartsByDefault(const Model& model) {
  return model.plan_defaults.warm_iterations > 0 && HoldsTrainedPlanVariables(model);
}

absl::StatusOr<PlanResult> Plan(const Model& model, const VecX<double>& initial,
                                const VecX<double>& goal, const PlanOptions& options,
                                const PlanLimits& limits, const PlanProgressCallback& progress,
                                const PlanCancelled& cancelled) {
  const NetworkSpec& spec = model.spec;
  if (absl::Status s = CheckPlanOptions(options, limits, spec.timesteps, spec.codec.raw_dims());
      !s.ok()) {
    return s;
  }
  absl::StatusOr<PlanFrames> frames =
      EncodePlanFrames(spec, initial, goal, options.hold_frames, options.hold_dims);
  if (!frames.ok()) return frames.status();
  absl::StatusOr<std::unique_ptr<PlanFamily>> family =
      model.kind == ModelKind::kGlean ? MakePvrnnFamily(model, *frames, options)
                                      : MakeAutoregressiveFamily(model, *frames, options);
  if (!family.ok()) return family.status();
  absl::StatusOr<PlanResult> result = RunPlanLoop(**family, *frames, options, progress, cancelled);
  // A plan of NaN or Inf is no plan: the model's numbers overflowed, and no caller can use it.
  if (result.ok() && (!std::isfinite(result->loss) || !result->plan.allFinite())) {
    return absl::InternalError(absl::StrCat("the plan is not finite (loss = ", result->loss,
                                            "); the model '", model.name, "' overflows"));
  }
  return result;
}

absl::StatusOr<PlanResult> Plan(const Model& model, const VecX<double>& initial,
                                const VecX<double>& goal, const PlanOptions& options,
                                const PlanProgressCallback& progress,
                                const PlanCancelled& cancelled) {
  return Plan(model, initial, goal, options, PlanLimits(), progress, cancelled);
}

}  // namespace glean::models
