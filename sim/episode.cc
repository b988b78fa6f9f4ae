#include "sim/episode.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace glean::sim {
namespace {

int StepsPerFrame(const EpisodeOptions& o) {
  return static_cast<int>(std::lround(o.frame_duration_s / o.physics_dt_s));
}

int StepsOf(double seconds, double dt_s) { return static_cast<int>(std::lround(seconds / dt_s)); }

}  // namespace

absl::Status ValidateEpisodeOptions(const EpisodeOptions& o) {
  if (o.frames < 2 || o.frames > 10000) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.frames = ", o.frames, ", need 2..10000"));
  }
  if (!(o.physics_dt_s > 0 && o.physics_dt_s <= 0.01)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.physics_dt_s = ", o.physics_dt_s, ", need (0, 0.01]"));
  }
  if (!(o.frame_duration_s >= o.physics_dt_s && o.frame_duration_s <= 10)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.frame_duration_s = ", o.frame_duration_s, ", need [dt, 10] s"));
  }
  if (std::abs(StepsPerFrame(o) * o.physics_dt_s - o.frame_duration_s) > 1e-9) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.frame_duration_s = ", o.frame_duration_s,
                     " is not a whole number of physics steps of ", o.physics_dt_s, " s"));
  }
  for (const auto& [name, v] : {std::pair<const char*, double>{"release_s", o.release_s},
                                {"min_settle_s", o.min_settle_s},
                                {"max_settle_s", o.max_settle_s}}) {
    if (!(v >= 0 && v <= 10)) {
      return absl::InvalidArgumentError(absl::StrCat("options.", name, " = ", v, ", need [0, 10]"));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidatePlan(const ArmModel& arm, const FrameMatrix& plan,
                          const EpisodeOptions& options) {
  if (plan.rows() != options.frames || plan.cols() != kFrameDims) {
    return absl::InvalidArgumentError(absl::StrCat("plan has shape [", plan.rows(), ", ",
                                                   plan.cols(), "], need [", options.frames, ", ",
                                                   kFrameDims, "] (frames, dims)"));
  }
  for (Eigen::Index k = 0; k < plan.rows(); ++k) {
    for (int j = 0; j < kFrameDims; ++j) {
      const double v = plan(k, j);
      const std::string field = absl::StrCat("plan[", k, "][", j, "] (", kDimNames[j], ") = ", v);
      if (!std::isfinite(v))
        return absl::InvalidArgumentError(absl::StrCat(field, " is not finite"));
      if (j < kJoints) {
        const JointSpec& js = arm.joint(j);
        if (v < js.min_deg || v > js.max_deg) {
          return absl::InvalidArgumentError(absl::StrCat(field, " deg is outside ", js.name,
                                                         "'s limits [", js.min_deg, ", ",
                                                         js.max_deg, "] deg"));
        }
      } else if (j == kGripperDim && (v < 0 || v > 100)) {
        return absl::InvalidArgumentError(absl::StrCat(field, " is outside [0, 100]"));
      }
    }
  }
  return absl::OkStatus();
}

EpisodeReport FinishEpisode(const Scene& scene, const JointVector& hold_q_rad,
                            const EpisodeOptions& options, FrameMatrix frames, Simulation* sim) {
  ArmCommand hold;
  hold.q_rad = hold_q_rad;
  hold.gripper = 100;
  const double dt = sim->dt_s();
  for (int s = StepsOf(options.release_s, dt); s > 0; --s) sim->Step(hold);
  const int min_steps = StepsOf(options.min_settle_s, dt);
  const int max_steps = std::max(min_steps, StepsOf(options.max_settle_s, dt));
  for (int s = 0; s < max_steps; ++s) {
    if (s >= min_steps && sim->BlocksAtRest()) break;
    sim->Step(hold);
  }
  EpisodeReport r = ScoreEpisode(scene, *sim, options.frame_duration_s, options.frames);
  r.frames = std::move(frames);
  return r;
}

absl::StatusOr<EpisodeReport> ExecutePlan(const ArmModel& arm, const Scene& scene,
                                          const FrameMatrix& plan, const EpisodeOptions& options) {
  RETURN_IF_ERROR(ValidateEpisodeOptions(options));
  RETURN_IF_ERROR(ValidatePlan(arm, plan, options));
  ASSIGN_OR_RETURN(std::unique_ptr<Simulation> sim,
                   Simulation::Create(arm, scene, options.physics_dt_s));
  const int steps = StepsPerFrame(options);
  FrameMatrix frames;
  if (options.record_frames) {
    frames.resize(options.frames, kFrameDims);
    frames.row(0) = sim->Observe().transpose();
  }
  ArmCommand cmd;
  for (int k = 0; k < options.frames; ++k) {
    const int k1 = std::min(k + 1, options.frames - 1);
    const JointVector q0 = DegToRad(plan.row(k).head<kJoints>().transpose());
    const JointVector q1 = DegToRad(plan.row(k1).head<kJoints>().transpose());
    const double g0 = plan(k, kGripperDim), g1 = plan(k1, kGripperDim);
    cmd.qd_rad_s = (q1 - q0) / options.frame_duration_s;
    for (int s = 1; s <= steps; ++s) {
      const double a = static_cast<double>(s) / steps;
      cmd.q_rad = q0 + a * (q1 - q0);
      cmd.gripper = g0 + a * (g1 - g0);
      sim->Step(cmd);
    }
    if (options.record_frames && k + 1 < options.frames) {
      frames.row(k + 1) = sim->Observe().transpose();
    }
  }
  const JointVector last = DegToRad(plan.row(options.frames - 1).head<kJoints>().transpose());
  return FinishEpisode(scene, last, options, std::move(frames), sim.get());
}

}  // namespace glean::sim
