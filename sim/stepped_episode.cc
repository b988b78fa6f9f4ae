#include "sim/stepped_episode.h"

#include <algorithm>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace glean::sim {

absl::StatusOr<std::unique_ptr<SteppedEpisode>> SteppedEpisode::Start(
    const ArmModel& arm, const Scene& scene, const EpisodeOptions& options,
    const Proprioception& first_command) {
  GLEAN_RETURN_IF_ERROR(ValidateEpisodeOptions(options));
  GLEAN_RETURN_IF_ERROR(ValidateCommand(arm, first_command, "command"));
  GLEAN_ASSIGN_OR_RETURN(
      std::unique_ptr<Simulation> sim,
      Simulation::Create(arm, scene, options.physics_dt_s, options.contact_rule));
  return std::unique_ptr<SteppedEpisode>(
      new SteppedEpisode(arm, scene, options, first_command, std::move(sim)));
}

Proprioception SteppedEpisode::HomeCommand(const ArmModel& arm) {
  Proprioception p;
  p.head<kJoints>() = arm.home_deg();
  p(kGripperDim) = 100;
  return p;
}

SteppedEpisode::SteppedEpisode(const ArmModel& arm, const Scene& scene,
                               const EpisodeOptions& options, const Proprioception& first,
                               std::unique_ptr<Simulation> sim)
    : arm_(arm),
      scene_(scene),
      moved_scene_(scene),
      options_(options),
      sim_(std::move(sim)),
      last_command_(first) {
  // Due order: by frame, and in the given order within a frame.
  for (const Perturbation& p : options_.perturbations) {
    perturbations_.push_back(PerturbationRecord{p.frame, p.block, p.dx_cm, p.dy_cm, false, ""});
  }
  std::stable_sort(
      perturbations_.begin(), perturbations_.end(),
      [](const PerturbationRecord& a, const PerturbationRecord& b) { return a.frame < b.frame; });
  if (options_.record_frames) recorded_.resize(options_.frames, kFrameDims);
  ApplyPerturbationsAt(0);
  Observe();
}

SteppedEpisode::~SteppedEpisode() = default;

void SteppedEpisode::RunFrame(const Proprioception& from, const Proprioception& to) {
  const int steps = PhysicsStepsPerFrame(options_);
  const JointVector q0 = DegToRad(from.head<kJoints>());
  const JointVector q1 = DegToRad(to.head<kJoints>());
  const double g0 = from(kGripperDim), g1 = to(kGripperDim);
  ArmCommand cmd;
  cmd.qd_rad_s = (q1 - q0) / options_.frame_duration_s;
  for (int s = 1; s <= steps; ++s) {
    const double a = static_cast<double>(s) / steps;
    cmd.q_rad = q0 + a * (q1 - q0);
    cmd.gripper = g0 + a * (g1 - g0);
    sim_->Step(cmd);
  }
}

void SteppedEpisode::ApplyPerturbationsAt(int frame) {
  for (PerturbationRecord& p : perturbations_) {
    if (p.frame != frame) continue;
    p.applied =
        sim_->MoveBlock(p.block, Eigen::Vector2d(p.dx_cm, p.dy_cm) / 100, &p.not_applied_because);
    if (p.applied) moved_scene_.block_xy_cm[p.block] += Eigen::Vector2d(p.dx_cm, p.dy_cm);
  }
}

void SteppedEpisode::Observe() {
  observed_ = sim_->Observe();
  if (options_.record_frames) recorded_.row(frame_) = observed_.transpose();
}

absl::StatusOr<Frame> SteppedEpisode::Step(const Proprioception& command) {
  if (finished_) {
    return absl::InvalidArgumentError(
        absl::StrCat("step for frame ", frame_ + 1, ": the episode has finished"));
  }
  if (frame_ + 1 >= options_.frames) {
    return absl::InvalidArgumentError(
        absl::StrCat("step for frame ", frame_ + 1, ": the episode has ", options_.frames,
                     " frames (0..", options_.frames - 1, "); finish it"));
  }
  GLEAN_RETURN_IF_ERROR(ValidateCommand(arm_, command, "command"));
  RunFrame(last_command_, command);
  last_command_ = command;
  ++frame_;
  ApplyPerturbationsAt(frame_);
  Observe();
  return observed_;
}

absl::StatusOr<EpisodeReport> SteppedEpisode::Finish() {
  if (finished_) return absl::InvalidArgumentError("finish: the episode has already finished");
  finished_ = true;
  RunFrame(last_command_, last_command_);  // the last command held for one more frame
  EpisodeOptions ended = options_;
  ended.frames = frame_ + 1;
  FrameMatrix frames;
  if (options_.record_frames) frames = recorded_.topRows(ended.frames);
  EpisodeReport report = FinishEpisode(moved_scene_, DegToRad(last_command_.head<kJoints>()), ended,
                                       std::move(frames), sim_.get());
  report.task = scene_.task;
  report.perturbations = perturbations_;
  // Perturbations due after the frame the episode ended at never came.
  for (PerturbationRecord& p : report.perturbations) {
    if (p.frame > frame_) p.not_applied_because = "the episode ended before this frame";
  }
  return report;
}

}  // namespace glean::sim
