// The task's world apart from the arm: a table, two 5 cm cubes and two 5 cm goal discs (markers
// on the table), and the sampler of scenes.
//
// Layout. The workspace centre is below the gripper's home position. Block 0 (the layout's
// "block1") lies behind the centre (farther from the robot, +x), block 1 ("block2") in front;
// disc 0 on the left (+y), disc 1 on the right. Each nominal position is perturbed by Gaussian
// noise (sigma 3 cm per coordinate, truncated at 2.5 sigma so every scene stays in reach).
#ifndef GLEAN_SIM_SCENE_H_
#define GLEAN_SIM_SCENE_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/arm_frame.h"
#include "sim/arm_model.h"

namespace glean::sim {

// Fixed geometry, in cm and kg.
struct TableSpec {
  double x_min_cm = 20, x_max_cm = 75;
  double y_min_cm = 10, y_max_cm = 80;
  double top_z_cm = 60;
};
inline constexpr double kBlockSizeCm = 5.0;
inline constexpr double kBlockMassKg = 0.1;
inline constexpr double kDiscDiameterCm = 5.0;

// Which block goes onto which disc; -1 when not given.
struct Task {
  int block = -1;
  int disc = -1;
  bool given() const { return block >= 0 && disc >= 0; }
};

// The four tasks in a fixed order: (block 0, disc 0), (0, 1), (1, 0), (1, 1).
inline Task TaskByIndex(int i) { return Task{(i / 2) % 2, i % 2}; }

// A value type. Blocks rest upright on the table, faces aligned with the world axes.
struct Scene {
  std::array<Eigen::Vector2d, kBlocks> block_xy_cm;
  std::array<Eigen::Vector2d, kDiscs> disc_xy_cm;
  Task task;
};

// The workspace centre: the gripper's home position projected on the table (cm).
Eigen::Vector2d WorkspaceCentreCm(const ArmModel& arm);

// The smallest gap (cm) between the footprints of two axis-aligned blocks; negative on overlap.
double BlockGapCm(const Eigen::Vector2d& a, const Eigen::Vector2d& b);

// The table geometry every scene uses.
const TableSpec& Table();

// INVALID_ARGUMENT, naming the field and its value (e.g. "scene.block[1].y_cm = nan"), when a
// coordinate is not finite, an object is not wholly on the table, two objects overlap (block
// footprints, disc circles, a block footprint and a disc), or the task names no such block/disc.
absl::Status ValidateScene(const Scene& scene);

// Standard deviations (cm) of the scene sampler's Gaussian scatter about the nominal positions.
// The default is the paper's "sigma ~ 3 cm" for every coordinate.
struct SceneSpread {
  double block_x_cm = 3.0;
  double block_y_cm = 3.0;
  double disc_cm = 3.0;  // both coordinates
};

// INVALID_ARGUMENT naming the field unless every deviation is finite and in [0, 10] cm.
absl::Status ValidateSceneSpread(const SceneSpread& spread);

// A scene from `seed` for `task`: nominal positions plus Gaussian noise truncated at 2.5 sd,
// redrawn (a bounded number of times, reproducibly) until it is valid with at least `min_gap_cm`
// between objects. The same arguments always give the same scene, and the draws do not depend
// on `spread`, so scaling it scales every offset.
absl::StatusOr<Scene> SampleScene(const ArmModel& arm, uint64_t seed, Task task,
                                  const SceneSpread& spread = SceneSpread(),
                                  double min_gap_cm = 2.0);

// Nominal offsets (cm) from the workspace centre.
inline constexpr double kBlockOffsetCm = 8.0;  // block 0 at +x, block 1 at -x
inline constexpr double kDiscOffsetCm = 11.0;  // disc 0 at +y, disc 1 at -y

// True when a block footprint (a kBlockSizeCm square centred at block_xy_cm, rotated by yaw)
// overlaps a disc (kDiscDiameterCm) centred at disc_xy_cm, after growing both by gap_cm / 2.
bool FootprintOverlapsDisc(const Eigen::Vector2d& block_xy_cm, double block_yaw_rad,
                           const Eigen::Vector2d& disc_xy_cm, double gap_cm = 0);

}  // namespace glean::sim

#endif  // GLEAN_SIM_SCENE_H_
