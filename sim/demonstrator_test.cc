#include "sim/demonstrator.h"

#include <cmath>

#include "gtest/gtest.h"
#include "sim/episode.h"
#include "sim/sequence_generator.h"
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

// Demonstrations that recover: noise on every joint command, a grasp aimed off centre, the task
// block moved before the grasp. Each is the same twice, succeeds, replays as a plan (with its
// block move) and carries the block at the offset it aimed for.
TEST(DemonstratorTest, RecoveringDemonstrationsAreReproducibleSucceedAndReplay) {
  const ArmModel arm;
  DemoVariationRanges ranges;
  ranges.joint_noise_deg = 1;
  ranges.grasp_offset_cm = 1.5;
  ranges.move_fraction = 0.5;
  ranges.move_cm = 4;
  ASSERT_TRUE(ValidateDemoVariationRanges(ranges, kPlanFrames).ok());
  int moved = 0, offset_far = 0;
  for (int i = 0; i < 8; ++i) {
    int rejected = 0;
    absl::StatusOr<GeneratedSequence> g =
        GenerateSequence(arm, 2020, 0, i, SceneSpread(), DemoOptions(), &rejected, ranges);
    ASSERT_TRUE(g.ok()) << g.status();
    const ArmSequence& s = g->sequence;
    EXPECT_TRUE(g->report.success) << ReportToText(g->report);
    EXPECT_GT(s.variation.joint_noise_deg, 0);
    // The same demonstration again, bit for bit.
    DemoOptions options;
    options.variation = s.variation;
    absl::StatusOr<Demonstration> again = Demonstrate(arm, s.scene, options);
    ASSERT_TRUE(again.ok()) << again.status();
    EXPECT_EQ(again->frames, s.frames) << "sequence " << i;
    // Its frames executed as a plan, with the same block move, succeed.
    absl::StatusOr<EpisodeReport> replay =
        ExecutePlan(arm, s.scene, s.frames, ReplayOptions(options, s.scene, s.move_applied));
    ASSERT_TRUE(replay.ok()) << replay.status();
    EXPECT_TRUE(replay->success) << "sequence " << i << "\n" << ReportToText(*replay);
    if (std::abs(s.variation.grasp_offset_cm) > 0.75) ++offset_far;
    // Without the noise, the block sits where the grasp aimed along the fingers (the gripper's
    // x is the world's -x, and the grasp aims the gripper off the block).
    options.variation.joint_noise_deg = 0;
    absl::StatusOr<Demonstration> aimed = Demonstrate(arm, s.scene, options);
    ASSERT_TRUE(aimed.ok()) << aimed.status();
    ASSERT_EQ(aimed->report.grasps.size(), 1u) << ReportToText(aimed->report);
    EXPECT_NEAR(aimed->report.grasps[0].offset_cm.x(), s.variation.grasp_offset_cm, 0.3)
        << "sequence " << i;
    if (s.move_applied) {
      ++moved;
      // The block jumps at the move's frame, by the move, and is grasped all the same.
      const int b = s.scene.task.block, f = s.variation.move_frame;
      EXPECT_NEAR(s.frames(f, BlockXyzDim(b) + 1) - s.frames(f - 1, BlockXyzDim(b) + 1),
                  s.variation.move_dy_cm, 0.05);
      ASSERT_FALSE(g->report.grasps.empty());
      EXPECT_EQ(g->report.grasps[0].block, b);
    }
  }
  EXPECT_GT(moved, 0);
  EXPECT_GT(offset_far, 0);
}

TEST(DemonstratorTest, NoVariationIsTheNominalDemonstration) {
  const ArmModel arm;
  absl::StatusOr<Scene> scene = SampleScene(arm, 7, TaskByIndex(2));
  ASSERT_TRUE(scene.ok());
  DemoOptions options;
  options.variation.seed = 99;  // a seed alone changes nothing
  absl::StatusOr<Demonstration> a = Demonstrate(arm, *scene, DemoOptions());
  absl::StatusOr<Demonstration> b = Demonstrate(arm, *scene, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->frames, b->frames);
  EXPECT_EQ(DrawDemoVariation(DemoVariationRanges(), 5, *scene).any(), false);
}

TEST(DemonstratorTest, MovesAwayFromTheOtherBlockWhenAsked) {
  const ArmModel arm;
  DemoVariationRanges r;
  r.move_fraction = 1;
  r.move_cm = 3;
  r.move_away = true;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    absl::StatusOr<Scene> scene = SampleScene(arm, seed, TaskByIndex(static_cast<int>(seed) % 4));
    ASSERT_TRUE(scene.ok());
    const DemoVariation v = DrawDemoVariation(r, seed, *scene);
    ASSERT_NE(v.move_dy_cm, 0);
    const int task = scene->task.block;
    const double away = scene->block_xy_cm[task].y() - scene->block_xy_cm[1 - task].y();
    // Every sampled scene keeps the moved block on the table, so the sign is away's.
    EXPECT_GT(v.move_dy_cm * away, 0) << "seed " << seed;
    r.move_away = false;
    EXPECT_EQ(std::abs(DrawDemoVariation(r, seed, *scene).move_dy_cm), std::abs(v.move_dy_cm));
    r.move_away = true;
  }
}

TEST(DemonstratorTest, VariationRangesAreChecked) {
  DemoVariationRanges r;
  r.joint_noise_deg = 6;
  EXPECT_TRUE(HasError(ValidateDemoVariationRanges(r, kPlanFrames),
                       absl::StatusCode::kInvalidArgument, {"--demo_joint_noise_deg = 6"}));
  r = DemoVariationRanges();
  r.move_fraction = 0.5;
  EXPECT_TRUE(HasError(ValidateDemoVariationRanges(r, kPlanFrames),
                       absl::StatusCode::kInvalidArgument, {"--demo_move_cm = 0"}));
  r.move_cm = 3;
  r.move_last_frame = 80;
  EXPECT_TRUE(HasError(ValidateDemoVariationRanges(r, kPlanFrames),
                       absl::StatusCode::kInvalidArgument, {"--demo_move_frames = 2-80"}));
}

TEST(DemonstratorTest, NeedsATask) {
  absl::StatusOr<Scene> scene = SampleScene(ArmModel(), 1, Task{});
  ASSERT_TRUE(scene.ok());
  EXPECT_TRUE(HasError(Demonstrate(ArmModel(), *scene, DemoOptions()).status(),
                       absl::StatusCode::kInvalidArgument, {"scene.task"}));
}

}  // namespace
}  // namespace glean::sim
