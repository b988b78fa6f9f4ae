// The 8-DOF arm: 7 revolute joints and a parallel two-finger gripper, modelled on the Torobo Arm
// class (upper arm and forearm 0.30 m). Geometry, joint ranges, speed and torque limits, forward
// kinematics of the gripper centre and its Jacobians.
//
// Frame and units. World frame: x forward from the robot, y to its left, z up, origin on the
// floor, so that every position of the task lies in positive centimetres (x 25-65, y 25-65,
// z 60-85). Internally metres and radians; the 17-dim layout speaks deg and cm.
//
// Chain (all joint angles zero: the arm points straight up, the gripper's fingers close along
// the base's left-right axis):
//   shoulder point S (joints 0 and 1 intersect there)
//   J0 yaw about world z (reads kYawOffsetDeg when the arm faces +x),
//   J1 shoulder pitch about local y (positive leans forward), J2 upper-arm roll about local z,
//   upper arm 0.30 m along local z to the elbow,
//   J3 elbow pitch about local y (the elbow is bent kElbowOffsetDeg more than J3 reads),
//   J4 forearm roll about local z,
//   forearm 0.30 m to the wrist,
//   J5 wrist pitch about local y, J6 wrist roll about local z (reads kYawOffsetDeg at zero
//   relative roll), hand 0.16 m along local z from the wrist to the gripper centre (the point
//   midway between the finger pads).
// The fixed zero offsets of J0, J3 and J6 keep every joint reading of the task inside the arm
// models' codec range [-30, 120] deg.
#ifndef GLEAN_SIM_ARM_MODEL_H_
#define GLEAN_SIM_ARM_MODEL_H_

#include <Eigen/Core>
#include <array>

#include "sim/arm_frame.h"

namespace glean::sim {

using JointVector = Eigen::Matrix<double, kJoints, 1>;
using Jacobian6 = Eigen::Matrix<double, 6, kJoints>;
using Jacobian3 = Eigen::Matrix<double, 3, kJoints>;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegPerRad = 180.0 / kPi;
inline constexpr double kYawOffsetDeg = 45.0;
inline constexpr double kElbowOffsetDeg = 20.0;

// One revolute joint: software limits and its servo's limits. The inertia is the effective one
// the joint servo accelerates (sim/servo.h).
struct JointSpec {
  const char* name;
  double min_deg;
  double max_deg;
  double max_speed_deg_s;
  double max_torque_nm;
  double inertia_kgm2;
};

// The gripper: two fingers move symmetrically; the opening is the gap between the pads.
struct GripperSpec {
  double open_width_m = 0.09;     // gripper value 100
  double speed_m_s = 0.25;        // rate of change of the opening
  double finger_length_m = 0.05;  // along the hand axis, from 3 cm above the centre to 2 below
  double finger_width_m = 0.02;   // across the hand
  double finger_thickness_m = 0.01;
  double tip_below_centre_m = 0.02;   // fingertips this far past the gripper centre
  double palm_above_centre_m = 0.03;  // the palm's face this far behind the centre
};

// The pose of a frame in the world: position (m) and rotation (columns are the frame's axes).
struct Pose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

// Every joint frame of one configuration: for joint i, its axis (world, unit) and a point on it.
struct ChainFrames {
  std::array<Eigen::Vector3d, kJoints> axis;
  std::array<Eigen::Vector3d, kJoints> origin_m;
  Eigen::Vector3d elbow_m;
  Eigen::Vector3d wrist_m;
  Pose gripper;  // the gripper centre; its z axis points from the wrist to the fingertips
};

// A value type; thread-safe (const after construction).
class ArmModel {
 public:
  // The arm of the task, mounted with its shoulder at (5, 45, 100) cm.
  ArmModel();

  const JointSpec& joint(int i) const { return joints_[i]; }
  const GripperSpec& gripper() const { return gripper_; }
  const Eigen::Vector3d& shoulder_m() const { return shoulder_m_; }
  double upper_arm_m() const { return upper_arm_m_; }
  double forearm_m() const { return forearm_m_; }
  double hand_m() const { return hand_m_; }
  // Joint servo natural frequency and damping ratio (sim/servo.h).
  double servo_natural_frequency_rad_s() const { return 60.0; }
  double servo_damping_ratio() const { return 1.0; }

  // The home pose: the gripper, open and pointing down, above the workspace centre.
  const JointVector& home_deg() const { return home_deg_; }

  // Forward kinematics. q in radians (joint readings, offsets included).
  ChainFrames Frames(const JointVector& q_rad) const;
  Pose GripperPose(const JointVector& q_rad) const { return Frames(q_rad).gripper; }

  // d(gripper centre position, m)/dq and the geometric Jacobian [linear (m/rad); angular] of the
  // gripper frame, both in world coordinates.
  Jacobian3 PositionJacobian(const JointVector& q_rad) const;
  Jacobian6 GeometricJacobian(const JointVector& q_rad) const;

  // q clamped into the joint limits.
  JointVector ClampToLimits(const JointVector& q_rad) const;

 private:
  std::array<JointSpec, kJoints> joints_;
  GripperSpec gripper_;
  Eigen::Vector3d shoulder_m_;
  double upper_arm_m_ = 0.30;
  double forearm_m_ = 0.30;
  double hand_m_ = 0.16;
  JointVector home_deg_;
};

inline JointVector DegToRad(const JointVector& deg) { return deg / kDegPerRad; }
inline JointVector RadToDeg(const JointVector& rad) { return rad * kDegPerRad; }

}  // namespace glean::sim

#endif  // GLEAN_SIM_ARM_MODEL_H_
