#include "models/plan_frames.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace glean::models {
namespace {

// 1 on the channels of `dims`, 0 elsewhere.
VecX<float> ChannelMask(const Codec& codec, const std::vector<int>& dims) {
  VecX<float> mask = VecX<float>::Zero(codec.channels());
  for (int d : dims) mask.segment(codec.offset(d), codec.dim(d).bins).setOnes();
  return mask;
}

}  // namespace

std::vector<int> AllDims(const NetworkSpec& spec) {
  std::vector<int> dims(spec.codec.raw_dims());
  for (int d = 0; d < static_cast<int>(dims.size()); ++d) dims[d] = d;
  return dims;
}

std::vector<int> GoalDims(const NetworkSpec& spec) {
  return spec.goal_dims.empty() ? AllDims(spec) : spec.goal_dims;
}

absl::Status CheckRawFrame(const Codec& codec, const std::vector<int>& dims,
                           absl::Span<const double> values, absl::string_view field) {
  if (values.size() != dims.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", values.size(), " values given; the model needs ", dims.size()));
  }
  for (size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    const DimCodec& dim = codec.dim(dims[i]);
    if (!std::isfinite(v)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, "[", i, "] (", dim.name, ") = ", v, " is not finite"));
    }
    if (v < dim.min || v > dim.max) {
      return absl::InvalidArgumentError(absl::StrCat(field, "[", i, "] (", dim.name, ") = ", v,
                                                     " is outside the codec range [", dim.min, ", ",
                                                     dim.max, "]"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<PlanFrames> EncodePlanFrames(const NetworkSpec& spec, const VecX<double>& initial,
                                            const VecX<double>& goal, int hold_frames,
                                            const std::vector<int>& hold_dims) {
  const int T = spec.timesteps, D = spec.codec.raw_dims(), C = spec.codec.channels();
  PlanFrames f;
  f.goal_dims = GoalDims(spec);
  GLEAN_RETURN_IF_ERROR(CheckRawFrame(
      spec.codec, AllDims(spec), absl::MakeConstSpan(initial.data(), initial.size()), "initial"));
  GLEAN_RETURN_IF_ERROR(CheckRawFrame(spec.codec, f.goal_dims,
                                      absl::MakeConstSpan(goal.data(), goal.size()), "goal"));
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
  GLEAN_RETURN_IF_ERROR(CheckRawFrame(spec.codec, AllDims(spec),
                                      absl::MakeConstSpan(frame.data(), frame.size()),
                                      "observation.values"));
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
