// The checked and encoded form of a plan request that every model family plans from: the
// scored frames, their channel masks and the reference's frame weight.
#ifndef GLEAN_MODELS_PLAN_FRAMES_H_
#define GLEAN_MODELS_PLAN_FRAMES_H_

#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "models/eigen_types.h"
#include "models/network_spec.h"

namespace glean::models {

// How the goal frame's weight goes on in online planning once frames have been observed
// (docs/numerics.md sec. 14).
enum class GoalWeightSchedule {
  kConstant,         // frame_weight * goal_weight in every later step
  kPerObservedFrame  // frame_weight * goal_weight * observed_weight * (the scored observed frames)
};

// A value type, built once per plan and read by every shard.
struct PlanFrames {
  VecX<double> initial;        // [D] raw
  VecX<double> goal;           // raw, one per goal dim
  std::vector<int> goal_dims;  // the dims the goal gives (all dims when the model names none)
  MatR<double> initial_enc;    // [1, C]
  MatR<double> goal_enc;       // [1, C]; only the goal dims' channels are meaningful
  VecX<float> goal_mask;       // [C]: 1 on the goal dims' channels
  double frame_weight = 0;     // (T/3 [+ 1 when the goal gives only some dims]) / C
  int hold_frames = 0;         // frames 1..hold_frames also score the initial frame's...
  VecX<float> hold_mask;       // ...channels where this is 1 (hold_dims)
  // Online planning: frames 1..t as observed after the initial one, raw [t, D] and encoded
  // [t, C]. Frames window_first..t (frame 0 is the initial frame) are scored on every channel,
  // with frame_weight times observed_weight once t > 0, and the goal with GoalFrameWeight();
  // once frame T-1 is observed it takes the goal's place.
  Trajectory observed;
  MatR<double> observed_enc;
  int window_first = 0;
  double observed_weight = 1;
  double goal_weight = 1;
  GoalWeightSchedule goal_weight_schedule = GoalWeightSchedule::kConstant;

  // The weight of each observed frame in the window.
  double ObservedFrameWeight() const {
    return last_observed() > 0 ? frame_weight * observed_weight : frame_weight;
  }
  // The weight of the goal frame: frame_weight while only frame 0 is observed (the offline
  // plan's), then as goal_weight_schedule says.
  double GoalFrameWeight() const {
    if (last_observed() == 0) return frame_weight;
    if (goal_weight_schedule == GoalWeightSchedule::kConstant) return frame_weight * goal_weight;
    const int scored = last_observed() - window_first + 1;
    return frame_weight * goal_weight * observed_weight * scored;
  }

  int last_observed() const { return static_cast<int>(observed.rows()); }  // t
  // Frame k <= t, encoded, as a row [1, C].
  auto ObservedEncoded(int k) const {
    return k == 0 ? initial_enc.row(0) : observed_enc.row(k - 1);
  }
};

// The dims a frame gives (every dim, 0..D-1) and a goal gives (the spec's goal dims, or every
// dim when it names none), in request order.
std::vector<int> AllDims(const NetworkSpec& spec);
std::vector<int> GoalDims(const NetworkSpec& spec);

// The one check of every frame a plan or a session is given, local or served: one value per dim
// of `dims` (raw dim indices, in that order), each finite and inside its dim's codec range.
// INVALID_ARGUMENT names `field`, the index, the dim and the value: "goal: 3 values given; the
// model needs 2", "goal[1] (y) = 1.5 is outside the codec range [0, 1]".
absl::Status CheckRawFrame(const Codec& codec, const std::vector<int>& dims,
                           absl::Span<const double> values, absl::string_view field);

// `initial`: all D dims, raw; `goal`: the values of GoalDims(spec). Checks both with
// CheckRawFrame ("initial", "goal").
// REQUIRES: hold_frames and hold_dims already checked (CheckPlanOptions).
absl::StatusOr<PlanFrames> EncodePlanFrames(const NetworkSpec& spec, const VecX<double>& initial,
                                            const VecX<double>& goal, int hold_frames,
                                            const std::vector<int>& hold_dims);

// Appends `frame` (all D dims, raw) as frame t + 1 and slides the window to its last `window`
// frames (0: every frame). Checks it with CheckRawFrame ("observation.values"). REQUIRES:
// t + 1 < T.
absl::Status AddObservedFrame(const NetworkSpec& spec, const VecX<double>& frame, int window,
                              PlanFrames* frames);

// GD, the goal deviation: the squared Euclidean error of the last row of `plan` ([k, D] raw) on
// the goal dims.
double GoalDeviation(const PlanFrames& frames, const Trajectory& plan);

}  // namespace glean::models

#endif  // GLEAN_MODELS_PLAN_FRAMES_H_
