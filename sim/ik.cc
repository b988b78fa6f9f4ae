#include "sim/ik.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace glean::sim {

Eigen::Vector3d RotationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current) {
  const Eigen::AngleAxisd aa(target * current.transpose());
  return aa.axis() * aa.angle();
}

IkResult SolveIk(const ArmModel& arm, const Pose& target, const JointVector& start_rad,
                 const IkOptions& options) {
  IkResult r;
  JointVector q = arm.ClampToLimits(start_rad);
  const double w = options.orientation_weight_m;
  for (int it = 0; it <= options.max_iterations; ++it) {
    const Pose pose = arm.GripperPose(q);
    const Eigen::Vector3d ep = target.position_m - pose.position_m;
    const Eigen::Vector3d ew = RotationError(target.rotation, pose.rotation);
    r.q_rad = q;
    r.iterations = it;
    r.position_error_m = ep.norm();
    r.orientation_error_rad = ew.norm();
    if (r.position_error_m < options.position_tolerance_m &&
        r.orientation_error_rad < options.orientation_tolerance_rad) {
      r.converged = true;
      return r;
    }
    if (it == options.max_iterations) break;
    Jacobian6 j = arm.GeometricJacobian(q);
    j.bottomRows<3>() *= w;
    Eigen::Matrix<double, 6, 1> e;
    e << ep, w * ew;
    const Eigen::Matrix<double, 6, 6> jjt =
        j * j.transpose() +
        options.damping * options.damping * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu(jjt);
    const Eigen::Matrix<double, kJoints, 6> pinv = j.transpose() * lu.inverse();
    JointVector dq = pinv * e;
    // The exact null space of the 6x7 Jacobian (its last right singular vector), so the pull
    // toward the rest posture never disturbs the pose.
    const Eigen::JacobiSVD<Jacobian6> svd(j, Eigen::ComputeFullV);
    const JointVector null = svd.matrixV().col(kJoints - 1);
    dq += null * null.dot(options.nullspace_gain * (options.rest_rad - q));
    const double n = dq.norm();
    if (n > options.max_step_rad) dq *= options.max_step_rad / n;
    q = arm.ClampToLimits(q + dq);
  }
  return r;
}

}  // namespace glean::sim
