// Demonstrations for the arm task drawn reproducibly from a seed: the scene of a sequence, its
// demonstration, and a redraw while the demonstration fails. Shared by `glean-sim generate`
// (the dataset files) and the SimulatorService (demonstrations streamed to a client).
#ifndef GLEAN_SIM_SEQUENCE_GENERATOR_H_
#define GLEAN_SIM_SEQUENCE_GENERATOR_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "sim/arm_frame.h"
#include "sim/arm_model.h"
#include "sim/demonstrator.h"
#include "sim/report.h"
#include "sim/scene.h"

namespace glean::sim {

// How far demonstrations depart from the nominal one (DemoVariation), each drawn per sequence
// from its scene seed. All zero: nominal demonstrations, bit for bit as before.
struct DemoVariationRanges {
  double joint_noise_deg = 0;  // each demonstration's joint noise sd, uniform in [0, this]
  double grasp_offset_cm = 0;  // the grasp's aim along the fingers, uniform in [-this, this]
  double move_fraction = 0;    // the share of demonstrations whose task block is moved,
  double move_cm = 0;          // by a distance uniform in [this / 3, this] along +y or -y,
  int move_first_frame = 2;    // before a frame uniform in [move_first_frame, move_last_frame]
  int move_last_frame = 10;
  // The move's sign: false, drawn (+y or -y alike); true, away from the other block along y
  // (+y when they share a y), the other way where the block would leave the table, as
  // `glean experiment arm --perturb` moves it.
  bool move_away = false;

  bool any() const { return joint_noise_deg != 0 || grasp_offset_cm != 0 || move_fraction != 0; }
};

// INVALID_ARGUMENT naming the flag and the value for a range out of bounds (noise 0..5 deg,
// offset 0..3 cm, fraction 0..1, move 0..kMaxPerturbationCm, frames 1..frames-1 in order).
absl::Status ValidateDemoVariationRanges(const DemoVariationRanges& ranges, int frames);

// The episode that replays a demonstration made with `demo` in `scene`: its block move, if it
// was applied, as a perturbation.
EpisodeOptions ReplayOptions(const DemoOptions& demo, const Scene& scene, bool move_applied);

// Sequence `scene_seed`'s variation drawn from `ranges` for `scene` (whose blocks give the move's
// sign under `move_away`).
DemoVariation DrawDemoVariation(const DemoVariationRanges& ranges, uint64_t scene_seed,
                                const Scene& scene);

// One demonstration as a dataset keeps it.
struct ArmSequence {
  Scene scene;
  uint64_t scene_seed = 0;
  int grasp_frame = -1;
  int last_moving_frame = -1;
  FrameMatrix frames;  // [80, 17]
  // With variation: what was drawn, whether the block move happened, and where the grasped
  // block sat in the gripper frame (cm).
  DemoVariation variation;
  bool move_applied = false;
  Eigen::Vector3d grasp_offset_cm = Eigen::Vector3d::Zero();
};

// One demonstration and its own execution's report.
struct GeneratedSequence {
  ArmSequence sequence;
  EpisodeReport report;
};

// Sequence `index` of split `split` (0 train, 1 test) from `seed`: the task TaskByIndex(index),
// the scene seed a hash of (seed, split, index, attempt), its variation drawn from `variation`
// with that seed, redrawn with the next attempt (at most 20) while the demonstration fails (with
// a variation: or its frames, replayed as a plan with its block move, fail);
// `rejected` counts the redraws. Deterministic.
absl::StatusOr<GeneratedSequence> GenerateSequence(const ArmModel& arm, uint64_t seed, int split,
                                                   int index, const SceneSpread& spread,
                                                   const DemoOptions& demo, int* rejected,
                                                   const DemoVariationRanges& variation = {});

}  // namespace glean::sim

#endif  // GLEAN_SIM_SEQUENCE_GENERATOR_H_
