#include "sim/arm_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace glean::sim {
namespace {

Eigen::Matrix3d RotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3d RotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}

}  // namespace

ArmModel::ArmModel()
    : joints_{{
          // name, min, max (deg), speed (deg/s), torque (N m), effective inertia (kg m^2)
          {"joint_0", -10, 100, 90, 120, 1.2},
          {"joint_1", -10, 115, 90, 120, 1.2},
          {"joint_2", -25, 25, 90, 60, 0.15},
          {"joint_3", -20, 115, 90, 60, 0.4},
          {"joint_4", -25, 25, 150, 20, 0.03},
          {"joint_5", -25, 115, 150, 20, 0.03},
          {"joint_6", -10, 100, 150, 10, 0.01},
      }},
      shoulder_m_(0.05, 0.45, 1.00) {
  home_deg_ << kYawOffsetDeg, 60, 0, 95 - kElbowOffsetDeg, 0, 25, kYawOffsetDeg;
}

ChainFrames ArmModel::Frames(const JointVector& q) const {
  const double off = kYawOffsetDeg / kDegPerRad;
  ChainFrames f;
  Eigen::Matrix3d r = RotZ(q[0] - off);
  f.axis[0] = Eigen::Vector3d::UnitZ();
  f.origin_m[0] = shoulder_m_;
  f.axis[1] = r.col(1);
  f.origin_m[1] = shoulder_m_;
  r = r * RotY(q[1]);
  f.axis[2] = r.col(2);
  f.origin_m[2] = shoulder_m_;
  r = r * RotZ(q[2]);
  f.elbow_m = shoulder_m_ + upper_arm_m_ * r.col(2);
  f.axis[3] = r.col(1);
  f.origin_m[3] = f.elbow_m;
  r = r * RotY(q[3] + kElbowOffsetDeg / kDegPerRad);
  f.axis[4] = r.col(2);
  f.origin_m[4] = f.elbow_m;
  r = r * RotZ(q[4]);
  f.wrist_m = f.elbow_m + forearm_m_ * r.col(2);
  f.axis[5] = r.col(1);
  f.origin_m[5] = f.wrist_m;
  r = r * RotY(q[5]);
  f.axis[6] = r.col(2);
  f.origin_m[6] = f.wrist_m;
  r = r * RotZ(q[6] - off);
  f.gripper.rotation = r;
  f.gripper.position_m = f.wrist_m + hand_m_ * r.col(2);
  return f;
}

Jacobian3 ArmModel::PositionJacobian(const JointVector& q) const {
  return GeometricJacobian(q).topRows<3>();
}

Jacobian6 ArmModel::GeometricJacobian(const JointVector& q) const {
  const ChainFrames f = Frames(q);
  Jacobian6 j;
  for (int i = 0; i < kJoints; ++i) {
    j.block<3, 1>(0, i) = f.axis[i].cross(f.gripper.position_m - f.origin_m[i]);
    j.block<3, 1>(3, i) = f.axis[i];
  }
  return j;
}

JointVector ArmModel::ClampToLimits(const JointVector& q) const {
  JointVector out;
  for (int i = 0; i < kJoints; ++i) {
    out[i] = std::clamp(q[i], joints_[i].min_deg / kDegPerRad, joints_[i].max_deg / kDegPerRad);
  }
  return out;
}

}  // namespace glean::sim
