#include "sim/episode.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "sim/stepped_episode.h"

namespace glean::sim {
namespace {

int StepsOf(double seconds, double dt_s) { return static_cast<int>(std::lround(seconds / dt_s)); }

}  // namespace

int PhysicsStepsPerFrame(const EpisodeOptions& o) {
  return static_cast<int>(std::lround(o.frame_duration_s / o.physics_dt_s));
}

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
  if (std::abs(PhysicsStepsPerFrame(o) * o.physics_dt_s - o.frame_duration_s) > 1e-9) {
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
  for (size_t i = 0; i < o.perturbations.size(); ++i) {
    const Perturbation& p = o.perturbations[i];
    const std::string field = absl::StrCat("perturbations[", i, "].");
    if (p.frame < 0 || p.frame >= o.frames) {
      return absl::InvalidArgumentError(absl::StrCat(field, "frame = ", p.frame, ", need 0..",
                                                     o.frames - 1, " (the episode's frames)"));
    }
    if (p.block < 0 || p.block >= kBlocks) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, "block = ", p.block, ", need 0..", kBlocks - 1));
    }
    for (const auto& [name, v] :
         {std::pair<const char*, double>{"dx_cm", p.dx_cm}, {"dy_cm", p.dy_cm}}) {
      if (!(std::abs(v) <= kMaxPerturbationCm)) {
        return absl::InvalidArgumentError(absl::StrCat(field, name, " = ", v, ", need [-",
                                                       kMaxPerturbationCm, ", ", kMaxPerturbationCm,
                                                       "] cm"));
      }
    }
  }
  return absl::OkStatus();
}

namespace {

// One value of a frame: finite, and for dims 0-7 within the limits a command must respect.
absl::Status CheckFrameValue(const ArmModel& arm, int dim, double v, absl::string_view prefix) {
  const std::string field = absl::StrCat(prefix, "[", dim, "] (", kDimNames[dim], ") = ", v);
  if (!std::isfinite(v)) return absl::InvalidArgumentError(absl::StrCat(field, " is not finite"));
  if (dim < kJoints) {
    const JointSpec& js = arm.joint(dim);
    if (v < js.min_deg || v > js.max_deg) {
      return absl::InvalidArgumentError(absl::StrCat(field, " deg is outside ", js.name,
                                                     "'s limits [", js.min_deg, ", ", js.max_deg,
                                                     "] deg"));
    }
  } else if (dim == kGripperDim && (v < 0 || v > 100)) {
    return absl::InvalidArgumentError(absl::StrCat(field, " is outside [0, 100]"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateCommand(const ArmModel& arm, const Eigen::Ref<const Eigen::VectorXd>& command,
                             const std::string& field) {
  if (command.size() != kProprioDims) {
    return absl::InvalidArgumentError(absl::StrCat(field, " has ", command.size(), " values, need ",
                                                   kProprioDims,
                                                   " (dims 0-7: joint_0..joint_6 deg, gripper)"));
  }
  for (int j = 0; j < kProprioDims; ++j)
    GLEAN_RETURN_IF_ERROR(CheckFrameValue(arm, j, command(j), field));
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
    const std::string prefix = absl::StrCat("plan[", k, "]");
    for (int j = 0; j < kFrameDims; ++j)
      GLEAN_RETURN_IF_ERROR(CheckFrameValue(arm, j, plan(k, j), prefix));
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

absl::StatusOr<EpisodeReport> ExecutePlan(
    const ArmModel& arm, const Scene& scene, const FrameMatrix& plan, const EpisodeOptions& options,
    const std::function<absl::Status(int frame)>& interrupted) {
  GLEAN_RETURN_IF_ERROR(ValidateEpisodeOptions(options));
  GLEAN_RETURN_IF_ERROR(ValidatePlan(arm, plan, options));
  if (interrupted) GLEAN_RETURN_IF_ERROR(interrupted(0));
  GLEAN_ASSIGN_OR_RETURN(
      std::unique_ptr<SteppedEpisode> episode,
      SteppedEpisode::Start(arm, scene, options, plan.row(0).head<kProprioDims>().transpose()));
  for (int k = 1; k < options.frames; ++k) {
    if (interrupted) GLEAN_RETURN_IF_ERROR(interrupted(k));
    GLEAN_RETURN_IF_ERROR(episode->Step(plan.row(k).head<kProprioDims>().transpose()).status());
  }
  return episode->Finish();
}

}  // namespace glean::sim
