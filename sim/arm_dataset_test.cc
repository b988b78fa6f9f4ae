#include "sim/arm_dataset.h"

#include "base/atomic_file.h"
#include "gtest/gtest.h"
#include "models/dataset.h"
#include "sim/demonstrator.h"
#include "sim/generate_command.h"
#include "sim/render_command.h"
#include "sim/replay_command.h"
#include "tests/testing/status_testing.h"
#include "tests/testing/temp_dir.h"

namespace glean::sim {
namespace {

using ::glean::testing::HasError;
using ::glean::testing::MakeTempDir;

TEST(ArmDatasetTest, RecoveringDemonstrationsKeepTheirVariationsAndReplay) {
  const ArmModel arm;
  DemoVariationRanges ranges;
  ranges.joint_noise_deg = 1;
  ranges.grasp_offset_cm = 1.5;
  ranges.move_fraction = 1;
  ranges.move_cm = 4;
  int rejected = 0;
  absl::StatusOr<std::vector<ArmSequence>> a =
      GenerateSplit(arm, 8, 0, 4, SceneSpread(), DemoOptions(), &rejected, ranges);
  ASSERT_TRUE(a.ok()) << a.status();
  const std::string dir = MakeTempDir("arm_dataset_variation_");
  ASSERT_TRUE(WriteArmDataset(dir, "train", *a).ok());
  absl::StatusOr<std::vector<ArmSequence>> b = ReadArmDataset(dir, "train");
  ASSERT_TRUE(b.ok()) << b.status();
  int moved = 0;
  for (size_t i = 0; i < a->size(); ++i) {
    const ArmSequence &x = (*a)[i], &y = (*b)[i];
    EXPECT_EQ(x.variation.seed, y.variation.seed);
    EXPECT_EQ(x.variation.joint_noise_deg, y.variation.joint_noise_deg);
    EXPECT_EQ(x.variation.grasp_offset_cm, y.variation.grasp_offset_cm);
    EXPECT_EQ(x.variation.move_frame, y.variation.move_frame);
    EXPECT_EQ(x.variation.move_dy_cm, y.variation.move_dy_cm);
    EXPECT_EQ(x.move_applied, y.move_applied);
    EXPECT_EQ(x.grasp_offset_cm, y.grasp_offset_cm);
    moved += y.move_applied ? 1 : 0;
  }
  EXPECT_GT(moved, 0);
  // Replayed from the files, with their block moves, every demonstration succeeds.
  absl::StatusOr<ReplaySummary> replay = ReplaySplit(dir, "train", EpisodeOptions(), false);
  ASSERT_TRUE(replay.ok()) << replay.status();
  EXPECT_EQ(replay->successes, 4);
  // A torn variations file is named.
  ASSERT_TRUE(WriteFileAtomically(dir + "/train_variations.csv", "index,seed\n0,1\n").ok());
  EXPECT_TRUE(HasError(ReadArmDataset(dir, "train").status(), absl::StatusCode::kInvalidArgument,
                       {"train_variations.csv: line 1 is not the variations header"}));
}

TEST(ArmDatasetTest, GeneratedSplitsAreBalancedReproducibleAndRoundTrip) {
  const ArmModel arm;
  int rejected = 0;
  absl::StatusOr<std::vector<ArmSequence>> a =
      GenerateSplit(arm, 5, 1, 4, SceneSpread(), DemoOptions(), &rejected);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_EQ(a->size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ((*a)[i].scene.task.block, TaskByIndex(i).block);
    EXPECT_EQ((*a)[i].scene.task.disc, TaskByIndex(i).disc);
  }
  const std::string dir = MakeTempDir("arm_dataset_");
  ASSERT_TRUE(WriteArmDataset(dir, "test", *a).ok());
  absl::StatusOr<std::vector<ArmSequence>> b = ReadArmDataset(dir, "test");
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const ArmSequence &x = (*a)[i], &y = (*b)[i];
    EXPECT_EQ(x.scene_seed, y.scene_seed);
    EXPECT_EQ(x.grasp_frame, y.grasp_frame);
    EXPECT_EQ(x.last_moving_frame, y.last_moving_frame);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(x.scene.block_xy_cm[k], y.scene.block_xy_cm[k]);  // %.17g is exact
      EXPECT_EQ(x.scene.disc_xy_cm[k], y.scene.disc_xy_cm[k]);
    }
    EXPECT_LT((x.frames - y.frames).cwiseAbs().maxCoeff(), 1e-9);
  }
  // The model side reads both files with the arm codec.
  for (const char* file : {"/test.npy", "/test.csv"}) {
    absl::StatusOr<models::Dataset> ds = models::LoadDataset(dir + file, ArmCodec(), kPlanFrames);
    ASSERT_TRUE(ds.ok()) << file << ": " << ds.status();
    EXPECT_EQ(ds->raw.size(), 4u);
    EXPECT_EQ(ds->encoded[0].cols(), 170);
  }
  // The same seed gives the same sequences.
  int rejected2 = 0;
  absl::StatusOr<std::vector<ArmSequence>> c =
      GenerateSplit(arm, 5, 1, 4, SceneSpread(), DemoOptions(), &rejected2);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(rejected, rejected2);
  for (int i = 0; i < 4; ++i) EXPECT_EQ((*a)[i].frames, (*c)[i].frames);
}

TEST(ArmDatasetTest, GenerateReplayAndRenderCommands) {
  const std::string dir = MakeTempDir("arm_commands_");
  GenerateCommand g;
  g.train = 4;
  g.test = 0;
  g.seed = 9;
  g.out_dir = dir;
  ASSERT_TRUE(RunGenerate(g).ok());
  absl::StatusOr<ReplaySummary> s = ReplaySplit(dir, "train", EpisodeOptions(), false);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->episodes, 4);
  EXPECT_EQ(s->successes, 4);
  EXPECT_LT(s->mean_placement_error_cm, 1.0);
  ReplayCommand r;
  r.data_dir = dir;
  EXPECT_TRUE(RunReplay(r).ok());
  RenderCommand c;
  c.data_dir = dir;
  c.index = 3;
  c.out_path = dir + "/episode.svg";
  ASSERT_TRUE(RunRender(c).ok());
  absl::StatusOr<std::string> svg = ReadFile(c.out_path);
  ASSERT_TRUE(svg.ok());
  EXPECT_NE(svg->find("side view"), std::string::npos);
  c.index = 4;
  EXPECT_TRUE(HasError(RunRender(c), absl::StatusCode::kInvalidArgument,
                       {"--index 4", "train has 4 sequences"}));
  r.data_dir = dir + "/missing";
  EXPECT_TRUE(HasError(RunReplay(r), absl::StatusCode::kNotFound, {"no train.csv or test.csv"}));
}

TEST(ArmDatasetTest, BadScenesFilesAreNamed) {
  std::vector<ArmSequence> seqs(1);
  EXPECT_TRUE(HasError(ParseScenesCsv("s.csv", "index,x\n", &seqs),
                       absl::StatusCode::kInvalidArgument, {"s.csv", "line 1"}));
  const std::string header =
      "index,task_block,task_disc,block0_x_cm,block0_y_cm,block1_x_cm,block1_y_cm,disc0_x_cm,"
      "disc0_y_cm,disc1_x_cm,disc1_y_cm,scene_seed,grasp_frame,last_moving_frame\n";
  EXPECT_TRUE(
      HasError(ParseScenesCsv("s.csv", header + "0,0,1,52,45,36,45,44,56,x,34,1,20,60\n", &seqs),
               absl::StatusCode::kInvalidArgument, {"s.csv", "line 2 field 10", "'x'"}));
  EXPECT_TRUE(
      HasError(ParseScenesCsv("s.csv", header + "0,0,1,52,45,52,46,44,56,44,34,1,20,60\n", &seqs),
               absl::StatusCode::kInvalidArgument, {"s.csv", "line 2", "overlaps"}));
  EXPECT_TRUE(
      ParseScenesCsv("s.csv", header + "0,0,1,52,45,36,45,44,56,44,34,1,20,60\n", &seqs).ok());
}

}  // namespace
}  // namespace glean::sim
