#include "sim/episode.h"

#include <cmath>
#include <limits>

#include "base/counter_rng.h"
#include "gtest/gtest.h"
#include "sim/demonstrator.h"
#include "sim/ik.h"
#include "tests/testing/status_testing.h"

namespace glean::sim {
namespace {

using ::glean::testing::HasError;

class EpisodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<Scene> s = SampleScene(arm_, 42, TaskByIndex(0));
    ASSERT_TRUE(s.ok()) << s.status();
    scene_ = *s;
    absl::StatusOr<Demonstration> d = Demonstrate(arm_, scene_, DemoOptions());
    ASSERT_TRUE(d.ok()) << d.status();
    ASSERT_TRUE(d->report.success) << ReportToText(d->report);
    demo_ = *d;
  }

  FrameMatrix HomePlan() const {
    FrameMatrix p = FrameMatrix::Zero(kPlanFrames, kFrameDims);
    for (int k = 0; k < kPlanFrames; ++k) {
      p.row(k).head<kJoints>() = arm_.home_deg().transpose();
      p(k, kGripperDim) = 100;
    }
    return p;
  }

  static bool Has(const EpisodeReport& r, FailureKind kind) {
    for (const Failure& f : r.failures) {
      if (f.kind == kind) return true;
    }
    return false;
  }

  static void ExpectFinite(const EpisodeReport& r) {
    for (const BlockOutcome& b : r.blocks) {
      EXPECT_TRUE(b.position_cm.allFinite());
      EXPECT_TRUE(std::isfinite(b.tilt_deg) && std::isfinite(b.placement_error_cm));
    }
    EXPECT_TRUE(std::isfinite(r.placement_error_cm));
    EXPECT_TRUE(r.frames.allFinite());
  }

  const ArmModel arm_;
  Scene scene_;
  Demonstration demo_;
};

TEST_F(EpisodeTest, SameSceneAndPlanGiveABitIdenticalReport) {
  EpisodeOptions o;
  o.record_frames = true;
  absl::StatusOr<EpisodeReport> a = ExecutePlan(arm_, scene_, demo_.frames, o);
  absl::StatusOr<EpisodeReport> b = ExecutePlan(arm_, scene_, demo_.frames, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(ReportToText(*a), ReportToText(*b));
  EXPECT_TRUE(a->success);
  EXPECT_EQ(a->frames.rows(), kPlanFrames);
}

TEST_F(EpisodeTest, ClosingBesideTheBlockGraspsNothing) {
  // The same movement planned for the block 6 cm nearer: the fingers close on air.
  Scene elsewhere = scene_;
  elsewhere.block_xy_cm[0].x() -= 6;
  ASSERT_TRUE(ValidateScene(elsewhere).ok()) << ValidateScene(elsewhere);
  absl::StatusOr<Demonstration> d = Demonstrate(arm_, elsewhere, DemoOptions());
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->report.grasps.size(), 1u);  // where the block is, it grasps
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, scene_, d->frames, EpisodeOptions());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->grasps.empty()) << ReportToText(*r);
  EXPECT_FALSE(r->success);
  EXPECT_TRUE(Has(*r, FailureKind::kNoGrasp)) << ReportToText(*r);
  EXPECT_NEAR((r->blocks[0].position_cm.head<2>() - scene_.block_xy_cm[0]).norm(), 0, 0.1);
}

TEST_F(EpisodeTest, ReleasingEarlyDropsTheBlockAndFails) {
  FrameMatrix plan = demo_.frames;
  ASSERT_GE(demo_.grasp_frame, 0);
  // Open the gripper mid-carry.
  const int open_at = demo_.grasp_frame + 15;
  for (int k = open_at; k < kPlanFrames; ++k) plan(k, kGripperDim) = 100;
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, scene_, plan, EpisodeOptions());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->success) << ReportToText(*r);
  EXPECT_TRUE(Has(*r, FailureKind::kDropped)) << ReportToText(*r);
  ASSERT_FALSE(r->releases.empty());
  EXPECT_LE(r->releases[0].frame, open_at + 1);
  ExpectFinite(*r);
}

TEST_F(EpisodeTest, DrivingIntoTheTableEndsInAReport) {
  FrameMatrix plan = demo_.frames;
  for (int k = 10; k < kPlanFrames; ++k) {
    plan(k, 1) = std::min(arm_.joint(1).max_deg, plan(k, 1) + 30);  // shoulder far forward
    plan(k, 3) = std::max(arm_.joint(3).min_deg, plan(k, 3) - 30);  // elbow straighter
  }
  EpisodeOptions o;
  o.record_frames = true;
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, scene_, plan, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(Has(*r, FailureKind::kHitTable)) << ReportToText(*r);
  EXPECT_FALSE(r->success);
  ExpectFinite(*r);
  // The gripper never went below the table top.
  for (int k = 0; k < kPlanFrames; ++k) {
    EXPECT_GE(r->frames(k, kGripperXyzDim + 2), Table().top_z_cm) << "frame " << k;
  }
}

TEST_F(EpisodeTest, PressingAClosedGripperOntoABlockEndsInAReport) {
  // The demonstration with the gripper closed from the start: the fingertips come down on the
  // block's top face and press it against the table.
  FrameMatrix plan = demo_.frames;
  for (int k = 1; k < kPlanFrames; ++k) plan(k, kGripperDim) = 0;
  EpisodeOptions o;
  o.record_frames = true;
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, scene_, plan, o);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectFinite(*r);
  EXPECT_FALSE(r->success) << ReportToText(*r);
  EXPECT_FALSE(Has(*r, FailureKind::kUnstable)) << ReportToText(*r);
  EXPECT_TRUE(Has(*r, FailureKind::kHitBlock)) << ReportToText(*r);
  EXPECT_TRUE(r->grasps.empty());
  // The arm stopped on the block: it is neither pushed into the table nor moved.
  EXPECT_LT(
      (r->blocks[0].position_cm - r->frames.row(0).segment<3>(BlockXyzDim(0)).transpose()).norm(),
      0.1);
  for (int k = 0; k < kPlanFrames; ++k) {
    EXPECT_NEAR(r->frames(k, BlockXyzDim(0) + 2), r->frames(0, BlockXyzDim(0) + 2), 0.1)
        << "frame " << k;
  }
}

TEST_F(EpisodeTest, GraspingTheOtherBlockIsNamed) {
  Scene other_task = scene_;
  other_task.task = Task{1, 0};  // the plan grasps block 0
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, other_task, demo_.frames, EpisodeOptions());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->success);
  EXPECT_TRUE(Has(*r, FailureKind::kWrongBlock)) << ReportToText(*r);
  EXPECT_TRUE(r->blocks[0].on_disc);  // block 0 is on disc 0 all the same
}

// A plan of the closed gripper pointing down: from home over to 8 cm above `start` (frames
// 0-19), down to it (20-29), then in a straight line to `end` (30-59) and held there, solved by
// IK frame by frame.
FrameMatrix ClosedGripperLinePlan(const ArmModel& arm, const Eigen::Vector3d& start,
                                  const Eigen::Vector3d& end) {
  FrameMatrix plan = FrameMatrix::Zero(kPlanFrames, kFrameDims);
  IkOptions ik;
  ik.rest_rad = DegToRad(arm.home_deg());
  JointVector q = ik.rest_rad;
  const Pose home = arm.GripperPose(q);
  const Eigen::Vector3d above_start = start + Eigen::Vector3d(0, 0, 0.08);
  for (int k = 0; k < kPlanFrames; ++k) {
    Pose target;
    target.rotation = home.rotation;
    if (k < 20) {
      target.position_m = home.position_m + (k / 19.0) * (above_start - home.position_m);
    } else if (k < 30) {
      target.position_m = above_start + ((k - 19) / 10.0) * (start - above_start);
    } else {
      target.position_m = start + std::min(1.0, (k - 30) / 30.0) * (end - start);
    }
    q = SolveIk(arm, target, q, ik).q_rad;
    plan.row(k).head<kJoints>() = RadToDeg(q).transpose();
    plan(k, kGripperDim) = 0;
  }
  return plan;
}

// A plan sweeping the closed gripper through block 1 at `height_cm` above the table, from 8 cm in
// front of it to 8 cm behind it.
FrameMatrix SweepPlan(const ArmModel& arm, const Scene& scene, double height_cm) {
  const Eigen::Vector2d b = scene.block_xy_cm[1] / 100;
  const double z = (Table().top_z_cm + height_cm) / 100;
  return ClosedGripperLinePlan(arm, {b.x() - 0.08, b.y(), z}, {b.x() + 0.08, b.y(), z});
}

TEST_F(EpisodeTest, SweepingThroughABlockPushesItAndSaysSo) {
  // Low (fingertips 1 cm over the table): the block slides ahead of the fingers.
  absl::StatusOr<EpisodeReport> r =
      ExecutePlan(arm_, scene_, SweepPlan(arm_, scene_, 3.0), EpisodeOptions());
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectFinite(*r);
  EXPECT_TRUE(Has(*r, FailureKind::kDisturbed)) << ReportToText(*r);
  EXPECT_GT(r->blocks[1].position_cm.x() - scene_.block_xy_cm[1].x(), 5);
  EXPECT_FALSE(Has(*r, FailureKind::kUnstable)) << ReportToText(*r);
  EXPECT_TRUE(r->grasps.empty());
  // High (fingertips 1 cm under the block's top): pushed too, or tipped.
  r = ExecutePlan(arm_, scene_, SweepPlan(arm_, scene_, 6.0), EpisodeOptions());
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectFinite(*r);
  EXPECT_TRUE(Has(*r, FailureKind::kKnockedOver) || Has(*r, FailureKind::kDisturbed))
      << ReportToText(*r);
  EXPECT_FALSE(Has(*r, FailureKind::kUnstable)) << ReportToText(*r);
}

// A plan that brings the closed gripper down to 0.3 cm over block 1's top near its -x edge, then
// sweeps it 9 cm along +x while sinking 1 cm: the fingertips graze the top face, more sideways
// than down.
FrameMatrix GrazePlan(const ArmModel& arm, const Scene& scene) {
  const Eigen::Vector2d b = scene.block_xy_cm[1] / 100;
  const double top_m = (Table().top_z_cm + kBlockSizeCm) / 100;
  const Eigen::Vector3d start(b.x() - 0.01, b.y(),
                              top_m + arm.gripper().tip_below_centre_m + 0.003);
  return ClosedGripperLinePlan(arm, start, start + Eigen::Vector3d(0.09, 0, -0.01));
}

TEST_F(EpisodeTest, AGrazeSlidesOverTheBlockWhereTheOldRuleStalls) {
  const FrameMatrix plan = GrazePlan(arm_, scene_);
  const double block_x_cm = scene_.block_xy_cm[1].x();
  const double top_cm = Table().top_z_cm + kBlockSizeCm;
  const double tip_cm = 100 * arm_.gripper().tip_below_centre_m;
  EpisodeOptions o;
  o.record_frames = true;
  o.contact_rule = ContactRule::kStall;
  absl::StatusOr<EpisodeReport> stalled = ExecutePlan(arm_, scene_, plan, o);
  ASSERT_TRUE(stalled.ok()) << stalled.status();
  EXPECT_TRUE(Has(*stalled, FailureKind::kHitBlock)) << ReportToText(*stalled);
  // Stopped where the fingertips first met the top face, over the block.
  EXPECT_LT(stalled->frames(kPlanFrames - 1, kGripperXyzDim) - block_x_cm, 2.5);

  o.contact_rule = ContactRule::kSlide;
  absl::StatusOr<EpisodeReport> slid = ExecutePlan(arm_, scene_, plan, o);
  ASSERT_TRUE(slid.ok()) << slid.status();
  ExpectFinite(*slid);
  EXPECT_FALSE(Has(*slid, FailureKind::kHitBlock)) << ReportToText(*slid);
  EXPECT_FALSE(Has(*slid, FailureKind::kUnstable)) << ReportToText(*slid);
  EXPECT_FALSE(Has(*slid, FailureKind::kKnockedOver)) << ReportToText(*slid);
  // Past the block, at the end of the sweep.
  EXPECT_GT(slid->frames(kPlanFrames - 1, kGripperXyzDim) - block_x_cm, 7.0);
  // While over the top face the fingertips stayed on it, not in it.
  int over_top = 0;
  for (int k = 30; k < kPlanFrames; ++k) {
    const double x = slid->frames(k, kGripperXyzDim);
    if (std::abs(x - slid->frames(k, BlockXyzDim(1))) > kBlockSizeCm / 2 - 1) continue;
    ++over_top;
    EXPECT_GT(slid->frames(k, kGripperXyzDim + 2) - tip_cm, top_cm - 0.1) << "frame " << k;
  }
  EXPECT_GT(over_top, 5);
  // The block is where it was, give or take the drag of the fingers.
  EXPECT_LT((slid->blocks[1].position_cm.head<2>() - scene_.block_xy_cm[1]).norm(), 1.5);
}

TEST_F(EpisodeTest, PlansOffByACentimetreAndAHalfStillPlaceTheBlock) {
  // Planned for the block 1.5 cm off: along the fingers the block is carried with that offset;
  // across them the closing fingers centre it.
  for (int axis = 0; axis < 2; ++axis) {
    Scene planned = scene_;
    planned.block_xy_cm[0][axis] -= 1.5;
    absl::StatusOr<Demonstration> d = Demonstrate(arm_, planned, DemoOptions());
    ASSERT_TRUE(d.ok()) << d.status();
    absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, scene_, d->frames, EpisodeOptions());
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_TRUE(r->success) << "axis " << axis << "\n" << ReportToText(*r);
    EXPECT_NEAR(r->placement_error_cm, axis == 0 ? 1.5 : 0, 0.3) << "axis " << axis;
  }
  // 2.5 cm off across the fingers, a fingertip comes down on the block's top.
  Scene planned = scene_;
  planned.block_xy_cm[0].y() -= 2.5;
  absl::StatusOr<Demonstration> d = Demonstrate(arm_, planned, DemoOptions());
  ASSERT_TRUE(d.ok()) << d.status();
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, scene_, d->frames, EpisodeOptions());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->success);
  EXPECT_TRUE(Has(*r, FailureKind::kHitBlock)) << ReportToText(*r);
}

TEST_F(EpisodeTest, WildPlansNeverExplode) {
  const CounterRng rng(5, 9);
  for (uint64_t trial = 0; trial < 3; ++trial) {
    FrameMatrix plan = HomePlan();
    for (int k = 5; k < kPlanFrames; ++k) {
      for (int j = 0; j < kJoints; ++j) {
        const double u = rng.Uniform((trial * kPlanFrames + k) * 8 + j);
        plan(k, j) = arm_.joint(j).min_deg + u * (arm_.joint(j).max_deg - arm_.joint(j).min_deg);
      }
      plan(k, kGripperDim) = 100 * rng.Uniform((trial * kPlanFrames + k) * 8 + 7);
    }
    EpisodeOptions o;
    o.record_frames = true;
    absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, scene_, plan, o);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectFinite(*r);
    EXPECT_FALSE(Has(*r, FailureKind::kUnstable)) << ReportToText(*r);
  }
}

TEST_F(EpisodeTest, HoldingStillAtHomeTouchesNothing) {
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, scene_, HomePlan(), EpisodeOptions());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->success);
  EXPECT_TRUE(r->grasps.empty());
  for (int b = 0; b < kBlocks; ++b) {
    EXPECT_NEAR((r->blocks[b].position_cm.head<2>() - scene_.block_xy_cm[b]).norm(), 0, 0.01);
    EXPECT_LT(r->blocks[b].tilt_deg, 0.1);
  }
}

TEST_F(EpisodeTest, PlansOfTheWrongShapeAreRejected) {
  EXPECT_TRUE(HasError(ExecutePlan(arm_, scene_, HomePlan().topRows(79), EpisodeOptions()).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"plan has shape [79, 17]", "[80, 17]"}));
  EXPECT_TRUE(
      HasError(ExecutePlan(arm_, scene_, HomePlan().leftCols(16), EpisodeOptions()).status(),
               absl::StatusCode::kInvalidArgument, {"plan has shape [80, 16]"}));
}

TEST_F(EpisodeTest, NonFiniteValuesAreRejectedByField) {
  FrameMatrix plan = HomePlan();
  plan(12, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(HasError(ExecutePlan(arm_, scene_, plan, EpisodeOptions()).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"plan[12][3] (joint_3) = nan", "not finite"}));
  plan = HomePlan();
  plan(40, 13) = -std::numeric_limits<double>::infinity();
  EXPECT_TRUE(HasError(ExecutePlan(arm_, scene_, plan, EpisodeOptions()).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"plan[40][13] (block1_z) = -inf", "not finite"}));
}

TEST_F(EpisodeTest, AnglesOutsideTheJointLimitsAreRejected) {
  FrameMatrix plan = HomePlan();
  plan(5, 1) = 116;
  EXPECT_TRUE(HasError(ExecutePlan(arm_, scene_, plan, EpisodeOptions()).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"plan[5][1] (joint_1) = 116", "outside joint_1's limits [-10, 115]"}));
  plan = HomePlan();
  plan(79, 7) = 101;
  EXPECT_TRUE(HasError(ExecutePlan(arm_, scene_, plan, EpisodeOptions()).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"plan[79][7] (gripper) = 101", "outside [0, 100]"}));
}

TEST_F(EpisodeTest, OverlappingScenesAreRejected) {
  Scene s = scene_;
  s.block_xy_cm[1] = s.block_xy_cm[0] + Eigen::Vector2d(0, 3);
  EXPECT_TRUE(HasError(ExecutePlan(arm_, s, HomePlan(), EpisodeOptions()).status(),
                       absl::StatusCode::kInvalidArgument, {"scene.block[1]", "overlaps"}));
}

TEST_F(EpisodeTest, BadOptionsAreRejected) {
  EpisodeOptions o;
  o.frame_duration_s = 0.0995;
  o.physics_dt_s = 0.001;
  EXPECT_TRUE(HasError(ExecutePlan(arm_, scene_, HomePlan(), o).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"options.frame_duration_s = 0.0995", "whole number"}));
}

TEST_F(EpisodeTest, SlowerFramesStillSucceed) {
  // The same demonstration at 0.2 s per frame (twice as slow) places the block as well.
  EpisodeOptions o;
  o.frame_duration_s = 0.2;
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, scene_, demo_.frames, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->success) << ReportToText(*r);
}

}  // namespace
}  // namespace glean::sim
