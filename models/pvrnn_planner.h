// GLean's plan family (pvrnn-reference.md sec. 5): the plan variables are the adaptation
// variables A of every step and layer, one set per candidate, starting at 0; fresh posterior
// noise every iteration. The loss is the negative estimated lower bound on the scored frames
// (the initial frame, frames 1..hold_frames on the held dims, the goal dims at the last frame),
// each weighted by the request's frame weight.
#ifndef GLEAN_MODELS_PVRNN_PLANNER_H_
#define GLEAN_MODELS_PVRNN_PLANNER_H_

#include "absl/status/statusor.h"
#include "models/model.h"
#include "models/plan.h"
#include "models/plan_frames.h"

namespace glean::models {

// REQUIRES: model.kind is kGlean; options checked; `frames` encoded for model.spec.
absl::StatusOr<PlanResult> PlanPvrnn(const Model& model, const PlanFrames& frames,
                                     const PlanOptions& options,
                                     const PlanProgressCallback& progress,
                                     const PlanCancelled& cancelled);

}  // namespace glean::models

#endif  // GLEAN_MODELS_PVRNN_PLANNER_H_
