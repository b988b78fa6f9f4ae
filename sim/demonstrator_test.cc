#include "sim/demonstrator.h"

#include "gtest/gtest.h"
#include "tests/testing/status_testing.h"

namespace glean::sim {
namespace {

using ::glean::testing::HasError;

TEST(DemonstratorTest, EveryTaskSucceedsWithTheReferenceTiming) {
  const ArmModel arm;
  for (int t = 0; t < 4; ++t) {
    absl::StatusOr<Scene> scene = SampleScene(arm, 100 + t, TaskByIndex(t));
    ASSERT_TRUE(scene.ok()) << scene.status();
    absl::StatusOr<Demonstration> d = Demonstrate(arm, *scene, DemoOptions());
    ASSERT_TRUE(d.ok()) << d.status();
    const EpisodeReport& r = d->report;
    EXPECT_TRUE(r.success) << ReportToText(r);
    EXPECT_LT(r.placement_error_cm, 1.0);
    EXPECT_TRUE(r.failures.empty()) << ReportToText(r);
    EXPECT_EQ(r.solver_messages, 0);
    ASSERT_EQ(r.grasps.size(), 1u);
    EXPECT_EQ(r.grasps[0].block, TaskByIndex(t).block);
    // Grasp and end of the movement where the reference data has them (frames 19-29, 53-74).
    EXPECT_GE(d->grasp_frame, 15);
    EXPECT_LE(d->grasp_frame, 32);
    EXPECT_GE(d->last_moving_frame, 45);
    EXPECT_LE(d->last_moving_frame, 76);
    ASSERT_EQ(d->frames.rows(), kPlanFrames);
    ASSERT_EQ(d->frames.cols(), kFrameDims);
    for (int k = d->last_moving_frame + 1; k < kPlanFrames; ++k) {
      EXPECT_EQ(d->frames.row(k), d->frames.row(d->last_moving_frame)) << "padding frame " << k;
    }
    // Every value inside the arm models' codec range [-30, 120].
    EXPECT_GE(d->frames.minCoeff(), -30);
    EXPECT_LE(d->frames.maxCoeff(), 120);
    // Executed again as a plan, it succeeds too.
    absl::StatusOr<EpisodeReport> replay = ExecutePlan(arm, *scene, d->frames, EpisodeOptions());
    ASSERT_TRUE(replay.ok()) << replay.status();
    EXPECT_TRUE(replay->success) << ReportToText(*replay);
    EXPECT_LT(replay->placement_error_cm, 1.0);
  }
}

// As in the reference's demonstrations: the gripper closes once and reads closed to the last
// frame; the episode's end releases the block onto the disc.
TEST(DemonstratorTest, GripperClosedToTheEndLeavesTheReleaseToTheEpisode) {
  const ArmModel arm;
  DemoOptions closed;
  closed.open_at_disc = false;
  for (int t = 0; t < 4; ++t) {
    absl::StatusOr<Scene> scene = SampleScene(arm, 100 + t, TaskByIndex(t));
    ASSERT_TRUE(scene.ok()) << scene.status();
    absl::StatusOr<Demonstration> d = Demonstrate(arm, *scene, closed);
    ASSERT_TRUE(d.ok()) << d.status();
    absl::StatusOr<Demonstration> opened = Demonstrate(arm, *scene, DemoOptions());
    ASSERT_TRUE(opened.ok()) << opened.status();
    EXPECT_EQ(d->frames(kPlanFrames - 1, kGripperDim), 0);
    EXPECT_EQ(opened->frames(kPlanFrames - 1, kGripperDim), 100);
    for (int k = d->grasp_frame + 1; k < kPlanFrames; ++k)
      EXPECT_EQ(d->frames(k, kGripperDim), 0) << "frame " << k;
    EXPECT_LT(d->last_moving_frame, opened->last_moving_frame);
    const EpisodeReport& r = d->report;
    EXPECT_TRUE(r.success) << ReportToText(r);
    EXPECT_LT(r.placement_error_cm, 1.0);
    EXPECT_TRUE(r.failures.empty()) << ReportToText(r);
    ASSERT_EQ(r.releases.size(), 1u);
    EXPECT_LT(r.releases[0].height_above_table_cm, 1.0);
    absl::StatusOr<EpisodeReport> replay = ExecutePlan(arm, *scene, d->frames, EpisodeOptions());
    ASSERT_TRUE(replay.ok()) << replay.status();
    EXPECT_TRUE(replay->success) << ReportToText(*replay);
  }
}

TEST(DemonstratorTest, NeedsATask) {
  absl::StatusOr<Scene> scene = SampleScene(ArmModel(), 1, Task{});
  ASSERT_TRUE(scene.ok());
  EXPECT_TRUE(HasError(Demonstrate(ArmModel(), *scene, DemoOptions()).status(),
                       absl::StatusCode::kInvalidArgument, {"scene.task"}));
}

}  // namespace
}  // namespace glean::sim
