#include "models/plan_frames.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace glean::models {
namespace {

absl::Status CheckFrame(const VecX<double>& v, int expected, const char* field) {
  if (v.size() != expected) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " has ", v.size(), " values; the model needs ", expected));
  }
  for (int j = 0; j < v.size(); ++j) {
    if (!std::isfinite(v[j])) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, "[", j, "] = ", v[j], " is not finite"));
    }
  }
  return absl::OkStatus();
}

// 1 on the channels of `dims`, 0 elsewhere.
VecX<float> ChannelMask(const Codec& codec, const std::vector<int>& dims) {
  VecX<float> mask = VecX<float>::Zero(codec.channels());
  for (int d : dims) mask.segment(codec.offset(d), codec.dim(d).bins).setOnes();
  return mask;
}

}  // namespace

absl::StatusOr<PlanFrames> EncodePlanFrames(const NetworkSpec& spec, const VecX<double>& initial,
                                            const VecX<double>& goal, int hold_frames,
                                            const std::vector<int>& hold_dims) {
  const int T = spec.timesteps, D = spec.codec.raw_dims(), C = spec.codec.channels();
  PlanFrames f;
  f.goal_dims = spec.goal_dims;
  if (f.goal_dims.empty()) {
    for (int j = 0; j < D; ++j) f.goal_dims.push_back(j);
  }
  GLEAN_RETURN_IF_ERROR(CheckFrame(initial, D, "initial"));
  GLEAN_RETURN_IF_ERROR(CheckFrame(goal, static_cast<int>(f.goal_dims.size()), "goal"));
  f.initial = initial;
  f.goal = goal;

  // The two scored frames, encoded; the goal frame only on the goal dims' channels.
  Trajectory init_raw = initial.transpose();
  Trajectory goal_raw(1, D);
  for (int j = 0; j < D; ++j) goal_raw(0, j) = spec.codec.dim(j).min;
  for (size_t g = 0; g < f.goal_dims.size(); ++g) goal_raw(0, f.goal_dims[g]) = goal[g];
  auto init_enc = spec.codec.Encode(init_raw);
  if (!init_enc.ok())
    return absl::InvalidArgumentError(absl::StrCat("initial: ", init_enc.status().message()));
  auto goal_enc = spec.codec.Encode(goal_raw);
  if (!goal_enc.ok())
    return absl::InvalidArgumentError(absl::StrCat("goal: ", goal_enc.status().message()));
  f.initial_enc = *std::move(init_enc);
  f.goal_enc = *std::move(goal_enc);
  f.goal_mask = ChannelMask(spec.codec, f.goal_dims);
  f.hold_frames = hold_frames;
  f.hold_mask = ChannelMask(spec.codec, hold_frames > 0 ? hold_dims : std::vector<int>{});
  // The reference weights both frames by T/3, plus 1 when the goal gives only some dims; a held
  // frame counts as much as the first.
  f.frame_weight = (T / 3.0 + (static_cast<int>(f.goal_dims.size()) < D ? 1.0 : 0.0)) / C;
  return f;
}

absl::Status AddObservedFrame(const NetworkSpec& spec, const VecX<double>& frame, int window,
                              PlanFrames* frames) {
  const int D = spec.codec.raw_dims();
  GLEAN_RETURN_IF_ERROR(CheckFrame(frame, D, "observation"));
  auto enc = spec.codec.Encode(frame.transpose());
  if (!enc.ok())
    return absl::InvalidArgumentError(absl::StrCat("observation: ", enc.status().message()));
  const int t = frames->last_observed() + 1;
  frames->observed.conservativeResize(t, D);
  frames->observed.row(t - 1) = frame.transpose();
  frames->observed_enc.conservativeResize(t, spec.codec.channels());
  frames->observed_enc.row(t - 1) = enc->row(0);
  if (window > 0) frames->window_first = std::max(0, t - window + 1);
  return absl::OkStatus();
}

double GoalDeviation(const PlanFrames& frames, const Trajectory& plan) {
  double e = 0;
  for (size_t g = 0; g < frames.goal_dims.size(); ++g) {
    const double diff = plan(plan.rows() - 1, frames.goal_dims[g]) - frames.goal[g];
    e += diff * diff;
  }
  return e;
}

}  // namespace glean::models
