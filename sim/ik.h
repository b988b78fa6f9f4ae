// Damped-least-squares inverse kinematics of the gripper pose, with a null-space pull toward a
// rest posture (the arm has one redundant degree of freedom).
#ifndef GLEAN_SIM_IK_H_
#define GLEAN_SIM_IK_H_

#include "sim/arm_model.h"

namespace glean::sim {

struct IkOptions {
  int max_iterations = 200;
  double damping = 0.01;               // lambda of J^T (J J^T + lambda^2 I)^-1
  double orientation_weight_m = 0.1;   // metres of position error worth one radian
  double position_tolerance_m = 1e-5;  // converged below both tolerances
  double orientation_tolerance_rad = 1e-4;
  double max_step_rad = 0.2;    // per-iteration cap on |dq|
  double nullspace_gain = 0.2;  // pull toward `rest_rad`, per iteration
  JointVector rest_rad = JointVector::Zero();
};

struct IkResult {
  JointVector q_rad = JointVector::Zero();
  int iterations = 0;
  double position_error_m = 0;
  double orientation_error_rad = 0;
  bool converged = false;
};

// Iterates from `start_rad` (clamped into the joint limits); every iterate stays inside them.
// A pure function; thread-safe.
IkResult SolveIk(const ArmModel& arm, const Pose& target, const JointVector& start_rad,
                 const IkOptions& options);

// The rotation error of `current` toward `target` as a world rotation vector (axis * angle).
Eigen::Vector3d RotationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current);

}  // namespace glean::sim

#endif  // GLEAN_SIM_IK_H_
