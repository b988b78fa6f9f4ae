// Plan generation with the baseline models FM and SI (the paper's sec. 3.3); models::Plan
// (planner.h) calls it for models of those kinds, after its checks of the request.
//
// FM: the free variables are the motor (proprioceptive) inputs of steps 1..T-2, the dims a goal
// does not give, one variable u per dim and step with the raw value x = min + (max - min)
// sigmoid(u), encoded by the model's codec, so that every input is a valid encoded value inside
// the codec range. Step 0 reads the initial frame; the sensory dims run closed loop (each input
// is the previous prediction). The loss is the reconstruction term of the goal dims at the last
// frame, weighted as GLean's goal frame ((T/3 + 1) / C), with no prior on the motor sequence.
// The plan: frame 0 is the initial frame; frame k >= 1 has the motor values x of step k (at
// k = T-1, which no input reads, the network's prediction) and the predicted sensory dims. FM is
// deterministic: candidate n starts from the initial pose held throughout (u of the initial
// value) plus 0.3 standard-normal noise on every u, drawn from the seed, and candidates differ
// only by that.
//
// SI: the free variables are the initial latent's A, one per candidate, starting at 0 (GLean's
// A = 0); fresh posterior noise every iteration. The loss is GLean's: the reconstruction of the
// initial frame (all dims) and of the goal dims at the last frame, both weighted (T/3 [+ 1]) / C,
// plus w_I (2 / Z_l) KL(q || N(0, I)) of the initial latent. Fully closed loop.
//
// Both: Adam at the plan rate (epsilon rate / 10), K candidates split over fixed shards, the
// best candidate by its loss, the plan decoded by expectation as the reference decodes.
#ifndef GLEAN_MODELS_CLOSED_LOOP_PLANNER_H_
#define GLEAN_MODELS_CLOSED_LOOP_PLANNER_H_

#include <vector>

#include "absl/status/statusor.h"
#include "models/codec.h"
#include "models/eigen_types.h"
#include "models/model.h"
#include "models/planner.h"

namespace glean::models {

// The checked and encoded request, as models::Plan prepares it.
struct PlanFrames {
  VecX<double> initial;        // [D] raw
  VecX<double> goal;           // raw, one per goal dim
  std::vector<int> goal_dims;  // the dims the goal gives (all dims when the model names none)
  MatR<double> initial_enc;    // [1, C]
  MatR<double> goal_enc;       // [1, C]; only the goal dims' channels are meaningful
  VecX<float> goal_mask;       // [C]: 1 on the goal dims' channels
  double frame_weight = 0;     // (T/3 [+ 1 when the goal gives only some dims]) / C
  int hold_frames = 0;         // frames 1..hold_frames also score the initial frame's...
  VecX<float> hold_mask;       // ...channels where this is 1 (PlanOptions::hold_dims)
};

// REQUIRES: kind is kFm or kSi, the model's kind.
absl::StatusOr<PlanResult> PlanClosedLoop(const Model& model, ModelKind kind,
                                          const PlanFrames& frames, const PlanOptions& options,
                                          const PlanProgressCallback& progress,
                                          const PlanCancelled& cancelled);

// FM's motor inputs: for steps s >= 1 (columns s*rows + i), writes the codec's encoding of
// x = min + (max - min) sigmoid(u) of each motor dim into that dim's channels of `given`
// ([C, S*rows]). `u` is [motor dims, S*rows]; the columns of step 0 are not read.
template <typename S>
void SetMotorInputs(const Codec& codec, const std::vector<int>& motor_dims, const MatR<S>& u,
                    int rows, MatR<S>* given);

// The gradient on u from dL/dX (`input_grad`, [C, S*rows]) and the inputs `given` that
// SetMotorInputs wrote; 0 at step 0.
template <typename S>
void MotorGradient(const Codec& codec, const std::vector<int>& motor_dims, const MatR<S>& u,
                   const MatR<S>& given, const MatR<S>& input_grad, int rows, MatR<S>* grad);

}  // namespace glean::models

#endif  // GLEAN_MODELS_CLOSED_LOOP_PLANNER_H_
