// GLean's plan family (docs/numerics.md sec. 5): the plan variables are the adaptation
// variables A of every step and layer, one set per candidate, starting at 0; fresh posterior
// noise every iteration. The loss is the negative estimated lower bound on the scored frames
// (the initial frame, frames 1..hold_frames on the held dims, the goal dims at the last frame),
// each weighted by the request's frame weight.
#ifndef GLEAN_MODELS_PVRNN_PLANNER_H_
#define GLEAN_MODELS_PVRNN_PLANNER_H_

#include <memory>

#include "models/model.h"
#include "models/plan.h"
#include "models/plan_frames.h"
#include "models/plan_loop.h"
#include "models/pvrnn_kernel.h"

namespace glean::models {

// Lays the request's scored frames onto a shard's targets: the observed frames in the window
// (the initial frame alone offline), the held frames not yet observed, and the goal frame until
// it is observed, weighted frames.ObservedFrameWeight(), frames.frame_weight and
// frames.GoalFrameWeight(); every other step is unscored.
// REQUIRES: in->rows set; `frames` encoded for a spec of `timesteps` steps.
template <typename S>
void SetPvrnnPlanTargets(const PlanFrames& frames, int timesteps, ShardInputs<S>* in);

// The family for RunPlanLoop; it refers to all three arguments, which must outlive it.
// REQUIRES: model.kind is kGlean; options checked; `frames` encoded for model.spec.
std::unique_ptr<PlanFamily> MakePvrnnFamily(const Model& model, const PlanFrames& frames,
                                            const PlanOptions& options);

}  // namespace glean::models

#endif  // GLEAN_MODELS_PVRNN_PLANNER_H_
