#include "sim/arm_model.h"

#include <cmath>

#include "base/counter_rng.h"
#include "gtest/gtest.h"
#include "sim/ik.h"
#include "sim/scene.h"
#include "sim/servo.h"

namespace glean::sim {
namespace {

// A configuration drawn uniformly inside the joint limits, shrunk toward their middle.
JointVector RandomConfiguration(const ArmModel& arm, const CounterRng& rng, uint64_t i,
                                double shrink = 0.8) {
  JointVector q;
  for (int j = 0; j < kJoints; ++j) {
    const double mid = (arm.joint(j).min_deg + arm.joint(j).max_deg) / 2;
    const double half = (arm.joint(j).max_deg - arm.joint(j).min_deg) / 2 * shrink;
    q[j] = (mid + half * (2 * rng.Uniform(i * kJoints + j) - 1)) / kDegPerRad;
  }
  return q;
}

TEST(ArmModelTest, HomePointsDownAboveTheWorkspaceCentreInsideTheLimitsAndTheCodecRange) {
  const ArmModel arm;
  const Pose home = arm.GripperPose(DegToRad(arm.home_deg()));
  EXPECT_NEAR(home.rotation(2, 2), -1, 1e-12);  // hand axis points down
  EXPECT_NEAR(home.rotation.col(1).dot(Eigen::Vector3d::UnitY()), 1, 1e-12);  // fingers on y
  EXPECT_NEAR(100 * home.position_m.z() - Table().top_z_cm, 11.8, 0.1);
  for (int j = 0; j < kJoints; ++j) {
    EXPECT_GE(arm.home_deg()[j], arm.joint(j).min_deg);
    EXPECT_LE(arm.home_deg()[j], arm.joint(j).max_deg);
    // Every joint reading a plan may command lies in the arm models' codec range.
    EXPECT_GE(arm.joint(j).min_deg, -30);
    EXPECT_LE(arm.joint(j).max_deg, 120);
  }
}

TEST(ArmModelTest, JacobiansMatchCentralDifferences) {
  const ArmModel arm;
  const CounterRng rng(7, 1);
  const double h = 1e-6;
  for (uint64_t trial = 0; trial < 20; ++trial) {
    const JointVector q = RandomConfiguration(arm, rng, trial, 1.0);
    const Jacobian6 j = arm.GeometricJacobian(q);
    const Jacobian3 jp = arm.PositionJacobian(q);
    for (int i = 0; i < kJoints; ++i) {
      JointVector qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Pose pp = arm.GripperPose(qp), pm = arm.GripperPose(qm);
      const Eigen::Vector3d dv = (pp.position_m - pm.position_m) / (2 * h);
      const Eigen::Vector3d dw = RotationError(pp.rotation, pm.rotation) / (2 * h);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(jp(k, i), dv[k], 1e-7) << "trial " << trial << " joint " << i;
        EXPECT_NEAR(j(k, i), dv[k], 1e-7) << "trial " << trial << " joint " << i;
        EXPECT_NEAR(j(3 + k, i), dw[k], 1e-7) << "trial " << trial << " joint " << i;
      }
    }
  }
}

TEST(ArmModelTest, IkConvergesToReachablePosesFromHome) {
  const ArmModel arm;
  const CounterRng rng(11, 2);
  IkOptions options;
  options.rest_rad = DegToRad(arm.home_deg());
  int converged = 0;
  const int trials = 30;
  for (uint64_t trial = 0; trial < trials; ++trial) {
    // Targets around home: the FK of home plus up to +-15 deg on every joint.
    JointVector q = DegToRad(arm.home_deg());
    for (int j = 0; j < kJoints; ++j) q[j] += (2 * rng.Uniform(trial * kJoints + j) - 1) * 0.26;
    q = arm.ClampToLimits(q);
    const Pose target = arm.GripperPose(q);
    const IkResult r = SolveIk(arm, target, DegToRad(arm.home_deg()), options);
    if (r.converged) ++converged;
    const Pose reached = arm.GripperPose(r.q_rad);
    EXPECT_LT((reached.position_m - target.position_m).norm(), 1e-4) << "trial " << trial;
    for (int j = 0; j < kJoints; ++j) {
      EXPECT_GE(r.q_rad[j], arm.joint(j).min_deg / kDegPerRad - 1e-12);
      EXPECT_LE(r.q_rad[j], arm.joint(j).max_deg / kDegPerRad + 1e-12);
    }
  }
  EXPECT_GE(converged, trials - 1);
}

TEST(ArmModelTest, IkReachesTheScenesExtremesPointingDown) {
  const ArmModel arm;
  IkOptions options;
  options.rest_rad = DegToRad(arm.home_deg());
  const Eigen::Vector2d c = WorkspaceCentreCm(arm);
  const double block_z_cm = Table().top_z_cm + kBlockSizeCm / 2;
  // The farthest blocks (nominal offset + 2.5 sigma on each axis) at grasp height, and the
  // farthest discs at the height the gripper carries over them.
  const double reach_cm = kBlockOffsetCm + 7.5, side_cm = kDiscOffsetCm + 7.5;
  const Eigen::Vector3d targets_cm[] = {
      {c.x() + reach_cm, c.y() + 7.5, block_z_cm},
      {c.x() + reach_cm, c.y() - 7.5, block_z_cm},
      {c.x() - reach_cm, c.y() + 7.5, block_z_cm},
      {c.x() - reach_cm, c.y() - 7.5, block_z_cm},
      {c.x() + 7.5, c.y() + side_cm, block_z_cm + 8.5},
      {c.x() + 7.5, c.y() - side_cm, block_z_cm + 8.5},
      {c.x() - 7.5, c.y() + side_cm, block_z_cm + 8.5},
      {c.x() - 7.5, c.y() - side_cm, block_z_cm + 8.5},
  };
  for (const Eigen::Vector3d& t : targets_cm) {
    Pose target;
    target.rotation << -1, 0, 0, 0, 1, 0, 0, 0, -1;
    target.position_m = t / 100;
    const IkResult r = SolveIk(arm, target, DegToRad(arm.home_deg()), options);
    EXPECT_TRUE(r.converged) << t.transpose() << ": " << r.position_error_m << " m, "
                             << r.orientation_error_rad << " rad";
  }
}

TEST(ServoTest, TracksAStepWithinLimitsAndSettles) {
  const ArmModel arm;
  ServoState s;
  s.q_rad = DegToRad(arm.home_deg());
  JointVector target = s.q_rad;
  target[1] += 20 / kDegPerRad;
  double max_speed = 0;
  for (int step = 0; step < 1000; ++step) {
    StepJointServos(arm, target, JointVector::Zero(), 0.001, &s);
    max_speed = std::max(max_speed, std::abs(s.qd_rad_s[1]));
  }
  EXPECT_NEAR(s.q_rad[1], target[1], 1e-4);
  EXPECT_LE(max_speed, arm.joint(1).max_speed_deg_s / kDegPerRad + 1e-12);
  EXPECT_NEAR(StepGripperWidth(arm.gripper(), 0.09, 0, 0.1), 0.09 - 0.1 * arm.gripper().speed_m_s,
              1e-12);
}

}  // namespace
}  // namespace glean::sim
