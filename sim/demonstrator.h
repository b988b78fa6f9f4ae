// The scripted demonstrator: for a scene and its task (block i onto disc j), a grasp-and-place
// movement through waypoints (above the block, down, close, lift, carry above the disc, down,
// and open unless the gripper is to stay closed to the end), each a straight line of the gripper
// centre with a minimum-jerk time profile, solved by damped-least-squares IK every 10 ms (a knot),
// executed in the simulator and recorded in the 17-dim layout once per frame. Frames after the
// movement repeat the last one (padding).
//
// Demonstrations that recover (DemoVariation): the demonstrator then watches the world at every
// knot. Joint noise is added to the commands it executes (DART: the arm is pushed off its path and
// the next commands bring it back); the grasp aims off the block's centre along the fingers; the
// task block may be moved before the grasp. Until the grasp the waypoints follow the block where
// it is measured, and after it the carry and placement aim the held block, at the offset measured
// between it and the gripper, onto the disc; each time a waypoint moves, the rest of the segment is
// re-solved from the path's current point to the new waypoint.
#ifndef GLEAN_SIM_DEMONSTRATOR_H_
#define GLEAN_SIM_DEMONSTRATOR_H_

#include "absl/status/statusor.h"
#include "sim/arm_model.h"
#include "sim/episode.h"
#include "sim/scene.h"

namespace glean::sim {

// How a demonstration departs from the nominal one, drawn per demonstration (sequence_generator.h)
// from the ranges of DemoVariationRanges. All zero: the nominal demonstration, bit for bit.
struct DemoVariation {
  uint64_t seed = 0;           // the joint noise's draws
  double joint_noise_deg = 0;  // sd of the noise on every joint command, drawn per frame
  double grasp_offset_cm = 0;  // where the grasp aims, along the fingers (world x), off centre
  int move_frame = 0;          // the task block is moved just before this frame is observed...
  double move_dy_cm = 0;       // ...by this much along y (0: not moved)

  bool any() const { return joint_noise_deg != 0 || grasp_offset_cm != 0 || move_dy_cm != 0; }
};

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
  DemoVariation variation;
};

struct Demonstration {
  FrameMatrix frames;          // [episode.frames, 17]
  int grasp_frame = -1;        // frame of the first grasp (-1: none)
  int last_moving_frame = -1;  // last recorded frame; later frames are padding
  EpisodeReport report;        // the demonstration's own execution, scored
  bool move_applied = false;   // the variation's block move happened
};

// INVALID_ARGUMENT for a bad scene or a scene without a task; FAILED_PRECONDITION when a
// waypoint is out of reach. A demonstration that fails in the simulator is returned with its
// report saying so. Deterministic; runs on the calling thread.
absl::StatusOr<Demonstration> Demonstrate(const ArmModel& arm, const Scene& scene,
                                          const DemoOptions& options);

}  // namespace glean::sim

#endif  // GLEAN_SIM_DEMONSTRATOR_H_
