// An episode run one frame at a time under commanded proprioception (dims 0-7 of the 17-dim
// layout), for a controller in the loop: start it with the first frame's command and get frame 0
// observed; each Step gives the command of the next frame and returns that frame as observed;
// Finish holds the last command for one more frame, opens the gripper, lets the blocks settle and
// scores, as at the end of every executed plan.
//
// Between two frames the arm's targets move linearly from one command to the next at the physics
// rate, with the slope as the servos' feed-forward velocity (sim/episode.h): ExecutePlan is this
// class stepped through a plan's rows, so the same commands give bit-identical frames and report.
//
// Scripted perturbations (EpisodeOptions::perturbations) are applied just before their frame is
// observed. Owned by one caller; not thread-safe, and since the ODE world and its per-thread data
// belong to the thread that started it, start, step and finish it on one thread.
#ifndef GLEAN_SIM_STEPPED_EPISODE_H_
#define GLEAN_SIM_STEPPED_EPISODE_H_

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/arm_frame.h"
#include "sim/arm_model.h"
#include "sim/episode.h"
#include "sim/report.h"
#include "sim/scene.h"
#include "sim/simulation.h"

namespace glean::sim {

// Dims 0-7 of a frame: joint_0..joint_6 (deg), gripper (0 closed .. 100 open).
using Proprioception = Eigen::Matrix<double, kProprioDims, 1>;

class SteppedEpisode {
 public:
  // INVALID_ARGUMENT naming the field for a bad scene, options or first command
  // ("command[7] (gripper) = 120 is outside [0, 100]").
  static absl::StatusOr<std::unique_ptr<SteppedEpisode>> Start(const ArmModel& arm,
                                                               const Scene& scene,
                                                               const EpisodeOptions& options,
                                                               const Proprioception& first_command);
  // The arm's home pose with the gripper open: the command of a robot that has not moved yet.
  static Proprioception HomeCommand(const ArmModel& arm);

  ~SteppedEpisode();
  SteppedEpisode(const SteppedEpisode&) = delete;
  SteppedEpisode& operator=(const SteppedEpisode&) = delete;

  // The index of the last observed frame (0 after Start), and the frames there are in all.
  int frame() const { return frame_; }
  int frames() const { return options_.frames; }
  bool finished() const { return finished_; }
  const Frame& observed() const { return observed_; }

  // Runs one frame towards `command`, the command of frame frame() + 1, and returns that frame.
  // INVALID_ARGUMENT for a bad command (naming it), after Finish, or past the last frame.
  absl::StatusOr<Frame> Step(const Proprioception& command);

  // Ends the episode (possibly before its last frame: the report then counts frame() + 1
  // frames) and reports. INVALID_ARGUMENT when it has already finished.
  absl::StatusOr<EpisodeReport> Finish();

 private:
  SteppedEpisode(const ArmModel& arm, const Scene& scene, const EpisodeOptions& options,
                 const Proprioception& first, std::unique_ptr<Simulation> sim);
  void RunFrame(const Proprioception& from, const Proprioception& to);
  void ApplyPerturbationsAt(int frame);
  void Observe();

  const ArmModel arm_;
  const Scene scene_;
  Scene moved_scene_;  // the scene with the applied perturbations, for the "disturbed" check
  const EpisodeOptions options_;
  std::unique_ptr<Simulation> sim_;
  Proprioception last_command_;
  Frame observed_;
  FrameMatrix recorded_;
  std::vector<PerturbationRecord> perturbations_;
  int frame_ = 0;
  bool finished_ = false;
};

}  // namespace glean::sim

#endif  // GLEAN_SIM_STEPPED_EPISODE_H_
