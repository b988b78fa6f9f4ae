// Executing a plan: 80 frames of the 17-dim layout, of which dims 0-7 (joint angles and the
// gripper) are commands. Each frame lasts frame_duration_s; the commands are interpolated
// linearly at the physics rate (1 ms) and tracked by the joint servos. Frame k's command is
// reached at t = k * frame_duration_s and the last one is held for one more frame; then the
// gripper opens, and the blocks settle before they are scored.
#ifndef GLEAN_SIM_EPISODE_H_
#define GLEAN_SIM_EPISODE_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/arm_model.h"
#include "sim/layout.h"
#include "sim/report.h"
#include "sim/scene.h"
#include "sim/simulation.h"

namespace glean::sim {

struct EpisodeOptions {
  int frames = kPlanFrames;
  double frame_duration_s = 0.1;
  double physics_dt_s = 0.001;
  double release_s = 0.5;     // the gripper opens during this time after the plan
  double min_settle_s = 0.2;  // then the blocks settle: at least this long,
  double max_settle_s = 1.5;  // at most this long, ending once they are at rest
  bool record_frames = false;
};

// INVALID_ARGUMENT unless the frame time is a whole number of physics steps, and every duration
// is positive and bounded.
absl::Status ValidateEpisodeOptions(const EpisodeOptions& options);

// INVALID_ARGUMENT naming the field and its value (e.g. "plan[12][3] = 130 deg is outside
// joint_3's limits [0, 118]"): a shape other than [options.frames, 17], a value that is not
// finite (any dim), a joint angle outside its limits, a gripper value outside [0, 100].
absl::Status ValidatePlan(const ArmModel& arm, const FrameMatrix& plan,
                          const EpisodeOptions& options);

// Runs one episode on the calling thread. Errors only for bad input (scene, plan, options); a
// plan that fails the task is a report with its failures named. Same inputs, bit-identical
// report.
absl::StatusOr<EpisodeReport> ExecutePlan(const ArmModel& arm, const Scene& scene,
                                          const FrameMatrix& plan, const EpisodeOptions& options);

// The end of every episode: holds `hold_q_rad`, opens the gripper, lets the blocks settle, and
// scores. `frames` (possibly empty) becomes the report's frames.
EpisodeReport FinishEpisode(const Scene& scene, const JointVector& hold_q_rad,
                            const EpisodeOptions& options, FrameMatrix frames, Simulation* sim);

}  // namespace glean::sim

#endif  // GLEAN_SIM_EPISODE_H_
