// Executing a plan: 80 frames of the 17-dim layout, of which dims 0-7 (joint angles and the
// gripper) are commands. Each frame lasts frame_duration_s; the commands are interpolated
// linearly at the physics rate (1 ms) and tracked by the joint servos. Frame k's command is
// reached at t = k * frame_duration_s and the last one is held for one more frame; then the
// gripper opens, and the blocks settle before they are scored.
#ifndef GLEAN_SIM_EPISODE_H_
#define GLEAN_SIM_EPISODE_H_

#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/arm_frame.h"
#include "sim/arm_model.h"
#include "sim/report.h"
#include "sim/scene.h"
#include "sim/simulation.h"

namespace glean::sim {

// A scripted disturbance of the world: block `block` is moved by (dx_cm, dy_cm) on the table
// just before frame `frame` is observed (at t = frame * frame_duration_s). It applies only to a
// block that has not been grasped yet; otherwise it is recorded in the report as not applied, and
// so is a move that would put the block off the table or into the other block.
struct Perturbation {
  int frame = 0;
  int block = 0;
  double dx_cm = 0;
  double dy_cm = 0;
};

struct EpisodeOptions {
  int frames = kPlanFrames;
  double frame_duration_s = 0.1;
  double physics_dt_s = 0.001;
  double release_s = 0.5;     // the gripper opens during this time after the plan
  double min_settle_s = 0.2;  // then the blocks settle: at least this long,
  double max_settle_s = 1.5;  // at most this long, ending once they are at rest
  bool record_frames = false;
  ContactRule contact_rule = ContactRule::kSlide;  // a press down onto a block's top
  std::vector<Perturbation> perturbations;         // any order; several at one frame apply in order
};

inline constexpr double kMaxPerturbationCm = 10;  // per axis

// Physics steps in one frame (frame_duration_s / physics_dt_s, rounded).
int PhysicsStepsPerFrame(const EpisodeOptions& options);

// INVALID_ARGUMENT unless the frame time is a whole number of physics steps, every duration
// is positive and bounded, and every perturbation names a frame of the episode, a block that
// exists and a finite offset of at most kMaxPerturbationCm per axis.
absl::Status ValidateEpisodeOptions(const EpisodeOptions& options);

// INVALID_ARGUMENT naming the field and its value (e.g. "plan[12][3] = 130 deg is outside
// joint_3's limits [0, 118]"): a shape other than [options.frames, 17], a value that is not
// finite (any dim), a joint angle outside its limits, a gripper value outside [0, 100].
absl::Status ValidatePlan(const ArmModel& arm, const FrameMatrix& plan,
                          const EpisodeOptions& options);

// INVALID_ARGUMENT naming `field` (e.g. "command[3] (joint_3) = 130") unless the 8 commanded
// values (dims 0-7) are finite, within the joint limits, and the gripper within [0, 100].
absl::Status ValidateCommand(const ArmModel& arm, const Eigen::Ref<const Eigen::VectorXd>& command,
                             const std::string& field);

// Runs one episode on the calling thread by stepping a SteppedEpisode through the plan's frames
// (sim/stepped_episode.h), so a stepped episode given the same frames ends identically. Errors only
// for bad input (scene, plan, options); a plan that fails the task is a report with its failures
// named. Same inputs, bit-identical report. `interrupted(frame)`, when given, is asked before
// each frame, the first included; a status other than OK stops the episode with that status (a
// drain, a client that left).
absl::StatusOr<EpisodeReport> ExecutePlan(
    const ArmModel& arm, const Scene& scene, const FrameMatrix& plan, const EpisodeOptions& options,
    const std::function<absl::Status(int frame)>& interrupted = nullptr);

// The end of every episode: holds `hold_q_rad`, opens the gripper, lets the blocks settle, and
// scores. `frames` (possibly empty) becomes the report's frames.
EpisodeReport FinishEpisode(const Scene& scene, const JointVector& hold_q_rad,
                            const EpisodeOptions& options, FrameMatrix frames, Simulation* sim);

}  // namespace glean::sim

#endif  // GLEAN_SIM_EPISODE_H_
