// The 17-dim sensory-motor frame of the arm task (docs/architecture.md sec. 3), the reference
// layout: dims 0-6 joint angles (deg), dim 7 gripper (0 closed .. 100 open), dims 8-10 gripper
// centre xyz, 11-13 block 1 centre xyz, 14-16 block 2 centre xyz (cm, world frame). Dims 0-7 are
// the proprioception, which a plan commands; dims 8-16 the exteroception.
#ifndef GLEAN_SIM_ARM_FRAME_H_
#define GLEAN_SIM_ARM_FRAME_H_

#include <Eigen/Core>

namespace glean::sim {

inline constexpr int kJoints = 7;
inline constexpr int kFrameDims = 17;
inline constexpr int kProprioDims = 8;
inline constexpr int kGripperDim = 7;
inline constexpr int kGripperXyzDim = 8;
inline constexpr int kBlocks = 2;
inline constexpr int kDiscs = 2;
// First dim of block b's xyz (b = 0, 1).
inline constexpr int BlockXyzDim(int b) { return 11 + 3 * b; }
inline constexpr int kPlanFrames = 80;

// Name and unit of each dim, as the arm model configs name them.
inline constexpr const char* kDimNames[kFrameDims] = {
    "joint_0",  "joint_1",  "joint_2",   "joint_3",   "joint_4",   "joint_5",
    "joint_6",  "gripper",  "gripper_x", "gripper_y", "gripper_z", "block1_x",
    "block1_y", "block1_z", "block2_x",  "block2_y",  "block2_z"};
inline constexpr const char* kDimUnits[kFrameDims] = {"deg", "deg", "deg", "deg", "deg", "deg",
                                                      "deg", "",    "cm",  "cm",  "cm",  "cm",
                                                      "cm",  "cm",  "cm",  "cm",  "cm"};

// A plan or a recorded episode: [frames, 17], row-major, raw units.
using FrameMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Frame = Eigen::Matrix<double, kFrameDims, 1>;

}  // namespace glean::sim

#endif  // GLEAN_SIM_ARM_FRAME_H_
