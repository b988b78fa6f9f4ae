// The scripted demonstrator: for a scene and its task (block i onto disc j), a grasp-and-place
// movement through waypoints (above the block, down, close, lift, carry above the disc, down,
// and open unless the gripper is to stay closed to the end), each a straight line of the gripper
// centre with a minimum-jerk time profile, solved by damped-least-squares IK every 10 ms, executed
// in the simulator and recorded in the 17-dim layout once per frame. Frames after the movement
// repeat the last one (padding).
#ifndef GLEAN_SIM_DEMONSTRATOR_H_
#define GLEAN_SIM_DEMONSTRATOR_H_

#include "absl/status/statusor.h"
#include "sim/arm_model.h"
#include "sim/episode.h"
#include "sim/scene.h"

namespace glean::sim {

struct DemoOptions {
  EpisodeOptions episode;           // frames, frame and physics time steps, release and settle
  double speed_m_s = 0.08;          // of the gripper along horizontal moves
  double vertical_s = 0.8;          // every descent and lift
  double min_move_s = 1.0;          // shortest horizontal move
  double approach_height_cm = 7.5;  // gripper centre above the block centre before descending
  double carry_height_cm = 8.5;     // ... while carrying
  double place_clearance_cm = 0.3;  // block bottom above the table when the gripper opens
  double close_s = 0.5;             // dwell while the gripper closes
  double open_s = 0.5;              // dwell while it opens
  double tail_s = 0.3;              // recorded after the movement, before the padding
  double ik_step_s = 0.01;          // IK knots; commands are interpolated between them
  // false: the gripper stays closed to the end of the movement, as in the reference's
  // demonstrations, and the episode's end opens it (the paper's control program releases the
  // block after the plan).
  bool open_at_disc = true;
};

struct Demonstration {
  FrameMatrix frames;          // [episode.frames, 17]
  int grasp_frame = -1;        // frame of the first grasp (-1: none)
  int last_moving_frame = -1;  // last recorded frame; later frames are padding
  EpisodeReport report;        // the demonstration's own execution, scored
};

// INVALID_ARGUMENT for a bad scene or a scene without a task; FAILED_PRECONDITION when a
// waypoint is out of reach. A demonstration that fails in the simulator is returned with its
// report saying so. Deterministic; runs on the calling thread.
absl::StatusOr<Demonstration> Demonstrate(const ArmModel& arm, const Scene& scene,
                                          const DemoOptions& options);

}  // namespace glean::sim

#endif  // GLEAN_SIM_DEMONSTRATOR_H_
