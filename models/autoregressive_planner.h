// The plan family of the baseline models FM and SI (the paper's sec. 3.3), on the plan loop
// (plan_loop.h); models::Plan (plan.h) plans models of those kinds with it after its checks.
//
// FM: the free variables are the motor (proprioceptive) inputs of steps 1..T-2, the dims a goal
// does not give, as u (motor_inputs.h). Step 0 reads the initial frame; the sensory dims run
// closed loop (each input is the previous prediction). The loss is the reconstruction term of the
// goal dims at the last frame, weighted as GLean's goal frame ((T/3 + 1) / C), with no prior on
// the motor sequence. The plan: frame 0 is the initial frame; frame k >= 1 has the motor values x
// of step k (at k = T-1, which no input reads, the network's prediction) and the predicted
// sensory dims. FM is deterministic: candidate n starts from the initial pose held throughout (u
// of the initial value) plus 0.3 standard-normal noise on every u, drawn from the seed, and
// candidates differ only by that.
//
// SI: the free variables are the initial latent's A, one per candidate, starting at 0 (GLean's
// A = 0); fresh posterior noise every iteration. The loss is GLean's: the reconstruction of the
// initial frame (all dims) and of the goal dims at the last frame, both weighted (T/3 [+ 1]) / C,
// plus w_I (2 / Z_l) KL(q || N(0, I)) of the initial latent. Fully closed loop.
#ifndef GLEAN_MODELS_AUTOREGRESSIVE_PLANNER_H_
#define GLEAN_MODELS_AUTOREGRESSIVE_PLANNER_H_

#include <memory>

#include "absl/status/statusor.h"
#include "models/model.h"
#include "models/plan.h"
#include "models/plan_frames.h"
#include "models/plan_loop.h"

namespace glean::models {

// The family for RunPlanLoop; it refers to all three arguments, which must outlive it. Errors
// when the weights do not fit the architecture or an FM model's goal leaves no motor dims.
// REQUIRES: model.kind is kFm or kSi; options checked; `frames` encoded for model.spec.
absl::StatusOr<std::unique_ptr<PlanFamily>> MakeAutoregressiveFamily(const Model& model,
                                                                     const PlanFrames& frames,
                                                                     const PlanOptions& options);

}  // namespace glean::models

#endif  // GLEAN_MODELS_AUTOREGRESSIVE_PLANNER_H_
