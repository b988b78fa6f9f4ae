#include "sim/stepped_episode.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "base/counter_rng.h"
#include "gtest/gtest.h"
#include "sim/arm_dataset.h"
#include "sim/episode.h"
#include "tests/testing/status_testing.h"

namespace glean::sim {
namespace {

using ::glean::testing::HasError;

// Shipped demonstrations of the authors' spread; the first few test sequences.
class SteppedEpisodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::vector<ArmSequence>> s =
        ReadArmDataset(std::string(GLEAN_SOURCE_DIR) + "/data/arm_refspread", "test");
    ASSERT_TRUE(s.ok()) << s.status();
    ASSERT_GE(s->size(), 3u);
    sequences_ = *std::move(s);
  }

  static Proprioception CommandOf(const FrameMatrix& plan, int k) {
    return plan.row(k).head<kProprioDims>().transpose();
  }

  // Steps `plan` through a SteppedEpisode; the frames each Step returned go to *stepped_frames.
  absl::StatusOr<EpisodeReport> Step(const ArmSequence& s, const FrameMatrix& plan,
                                     const EpisodeOptions& o, FrameMatrix* stepped_frames) {
    absl::StatusOr<std::unique_ptr<SteppedEpisode>> e =
        SteppedEpisode::Start(arm_, s.scene, o, CommandOf(plan, 0));
    if (!e.ok()) return e.status();
    stepped_frames->resize(o.frames, kFrameDims);
    stepped_frames->row(0) = (*e)->observed().transpose();
    for (int k = 1; k < o.frames; ++k) {
      absl::StatusOr<Frame> f = (*e)->Step(CommandOf(plan, k));
      if (!f.ok()) return f.status();
      EXPECT_EQ((*e)->frame(), k);
      stepped_frames->row(k) = f->transpose();
    }
    return (*e)->Finish();
  }

  const ArmModel arm_;
  std::vector<ArmSequence> sequences_;
};

TEST_F(SteppedEpisodeTest, SteppingAPlanGivesExecutePlansReportAndFramesBitForBit) {
  EpisodeOptions o;
  o.record_frames = true;
  for (int i = 0; i < 3; ++i) {
    const ArmSequence& s = sequences_[i];
    absl::StatusOr<EpisodeReport> whole = ExecutePlan(arm_, s.scene, s.frames, o);
    ASSERT_TRUE(whole.ok()) << whole.status();
    FrameMatrix stepped_frames;
    absl::StatusOr<EpisodeReport> stepped = Step(s, s.frames, o, &stepped_frames);
    ASSERT_TRUE(stepped.ok()) << stepped.status();
    EXPECT_EQ(ReportToText(*whole), ReportToText(*stepped)) << "sequence " << i;
    EXPECT_TRUE(stepped_frames == whole->frames) << "sequence " << i;  // exact, every value
    EXPECT_TRUE(whole->success) << ReportToText(*whole);
  }
}

TEST_F(SteppedEpisodeTest, ANoisyPlanLikeAModelsStepsAsItExecutes) {
  // A model's decoded plan is a demonstration with errors of a few degrees, not a scripted one.
  const CounterRng rng(17, 3);
  const ArmSequence& s = sequences_[2];
  FrameMatrix plan = s.frames;
  for (int k = 0; k < plan.rows(); ++k) {
    for (int j = 0; j < kJoints; ++j) {
      const double noise = 6 * rng.Uniform(k * kProprioDims + j) - 3;
      plan(k, j) = std::clamp(plan(k, j) + noise, arm_.joint(j).min_deg, arm_.joint(j).max_deg);
    }
    const double noise = 10 * rng.Uniform(k * kProprioDims + kGripperDim) - 5;
    plan(k, kGripperDim) = std::clamp(plan(k, kGripperDim) + noise, 0.0, 100.0);
  }
  EpisodeOptions o;
  o.record_frames = true;
  absl::StatusOr<EpisodeReport> whole = ExecutePlan(arm_, s.scene, plan, o);
  ASSERT_TRUE(whole.ok()) << whole.status();
  FrameMatrix stepped_frames;
  absl::StatusOr<EpisodeReport> stepped = Step(s, plan, o, &stepped_frames);
  ASSERT_TRUE(stepped.ok()) << stepped.status();
  EXPECT_EQ(ReportToText(*whole), ReportToText(*stepped));
  EXPECT_TRUE(stepped_frames == whole->frames);
  EXPECT_NE(ReportToText(*whole), ReportToText(*ExecutePlan(arm_, s.scene, s.frames, o)));
}

TEST_F(SteppedEpisodeTest, AnUnrecordedEpisodeObservesTheSameFrames) {
  EpisodeOptions recorded;
  recorded.record_frames = true;
  const ArmSequence& s = sequences_[1];
  absl::StatusOr<EpisodeReport> whole = ExecutePlan(arm_, s.scene, s.frames, recorded);
  ASSERT_TRUE(whole.ok());
  FrameMatrix stepped_frames;
  absl::StatusOr<EpisodeReport> stepped = Step(s, s.frames, EpisodeOptions(), &stepped_frames);
  ASSERT_TRUE(stepped.ok());
  EXPECT_TRUE(stepped_frames == whole->frames);
  EXPECT_EQ(stepped->frames.rows(), 0);
  EXPECT_EQ(stepped->placement_error_cm, whole->placement_error_cm);
}

TEST_F(SteppedEpisodeTest, APerturbationBeforeTheGraspMovesTheBlockInBothWays) {
  const ArmSequence& s = sequences_[0];
  ASSERT_GT(s.grasp_frame, 8);
  const int b = s.scene.task.block;
  EpisodeOptions o;
  o.record_frames = true;
  absl::StatusOr<EpisodeReport> still = ExecutePlan(arm_, s.scene, s.frames, o);
  o.perturbations = {Perturbation{8, b, 3, 0}};
  absl::StatusOr<EpisodeReport> moved = ExecutePlan(arm_, s.scene, s.frames, o);
  ASSERT_TRUE(still.ok() && moved.ok());
  ASSERT_EQ(moved->perturbations.size(), 1u);
  EXPECT_TRUE(moved->perturbations[0].applied) << moved->perturbations[0].not_applied_because;
  const int x = BlockXyzDim(b);
  EXPECT_EQ(moved->frames(7, x), still->frames(7, x));
  EXPECT_NEAR(moved->frames(8, x) - still->frames(8, x), 3, 1e-9);
  // The plan was made for the block where it was: the grasp misses or the block lands 3 cm off.
  EXPECT_GT(moved->placement_error_cm, still->placement_error_cm + 1);
  FrameMatrix stepped_frames;
  absl::StatusOr<EpisodeReport> stepped = Step(s, s.frames, o, &stepped_frames);
  ASSERT_TRUE(stepped.ok());
  EXPECT_EQ(ReportToText(*stepped), ReportToText(*moved));
  EXPECT_TRUE(stepped_frames == moved->frames);
}

TEST_F(SteppedEpisodeTest, AMovedBlockLeftAloneIsNotCountedAsDisturbed) {
  const ArmSequence& s = sequences_[0];
  const int other = 1 - s.scene.task.block;
  EpisodeOptions o;
  o.perturbations = {Perturbation{2, other, 0, -2}};
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, s.scene, s.frames, o);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r->perturbations[0].applied) << r->perturbations[0].not_applied_because;
  for (const Failure& f : r->failures) EXPECT_NE(f.kind, FailureKind::kDisturbed) << f.description;
  EXPECT_NEAR(r->blocks[other].position_cm.y(), s.scene.block_xy_cm[other].y() - 2, 0.2);
}

TEST_F(SteppedEpisodeTest, APerturbationAfterTheGraspIsRecordedAsNotApplied) {
  const ArmSequence& s = sequences_[0];
  ASSERT_GT(s.grasp_frame, 0);
  ASSERT_LT(s.grasp_frame + 5, kPlanFrames);
  EpisodeOptions o;
  absl::StatusOr<EpisodeReport> still = ExecutePlan(arm_, s.scene, s.frames, o);
  o.perturbations = {Perturbation{s.grasp_frame + 5, s.scene.task.block, 3, 0}};
  absl::StatusOr<EpisodeReport> r = ExecutePlan(arm_, s.scene, s.frames, o);
  ASSERT_TRUE(still.ok() && r.ok());
  ASSERT_EQ(r->perturbations.size(), 1u);
  EXPECT_FALSE(r->perturbations[0].applied);
  EXPECT_NE(r->perturbations[0].not_applied_because.find("was grasped"), std::string::npos)
      << r->perturbations[0].not_applied_because;
  EXPECT_EQ(r->placement_error_cm, still->placement_error_cm);
  EXPECT_EQ(r->success, still->success);
}

TEST_F(SteppedEpisodeTest, APerturbationIntoTheOtherBlockOrOffTheTableIsNotApplied) {
  // Test sequence 0: block 0 at (51.6, 43.2) cm, block 1 at (35.7, 47.6) cm; the table's x
  // starts at 20 cm.
  const ArmSequence& s = sequences_[0];
  ASSERT_NEAR(s.scene.block_xy_cm[0].x(), 51.6, 0.1);
  ASSERT_NEAR(s.scene.block_xy_cm[1].x(), 35.7, 0.1);
  EpisodeOptions o;
  o.frames = 5;
  o.perturbations = {Perturbation{1, 0, -10, 4},   // to (41.6, 47.2): 0.9 cm clear of block 1
                     Perturbation{2, 0, -5, 0},    // into block 1
                     Perturbation{3, 1, -10, 0},   // block 1 to x = 25.7
                     Perturbation{4, 1, -10, 0}};  // off the table's edge
  absl::StatusOr<std::unique_ptr<SteppedEpisode>> e =
      SteppedEpisode::Start(arm_, s.scene, o, SteppedEpisode::HomeCommand(arm_));
  ASSERT_TRUE(e.ok()) << e.status();
  for (int k = 1; k < o.frames; ++k)
    ASSERT_TRUE((*e)->Step(SteppedEpisode::HomeCommand(arm_)).ok());
  absl::StatusOr<EpisodeReport> r = (*e)->Finish();
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->perturbations.size(), 4u);
  EXPECT_TRUE(r->perturbations[0].applied) << r->perturbations[0].not_applied_because;
  EXPECT_FALSE(r->perturbations[1].applied);
  EXPECT_NE(r->perturbations[1].not_applied_because.find("overlap block 1"), std::string::npos);
  EXPECT_TRUE(r->perturbations[2].applied) << r->perturbations[2].not_applied_because;
  EXPECT_FALSE(r->perturbations[3].applied);
  EXPECT_NE(r->perturbations[3].not_applied_because.find("off the table"), std::string::npos);
  EXPECT_NEAR(r->blocks[0].position_cm.x(), s.scene.block_xy_cm[0].x() - 10, 0.1);
  EXPECT_NEAR(r->blocks[1].position_cm.x(), s.scene.block_xy_cm[1].x() - 10, 0.1);
}

TEST_F(SteppedEpisodeTest, AnEpisodeMayFinishEarly) {
  const ArmSequence& s = sequences_[0];
  EpisodeOptions o;
  o.record_frames = true;
  absl::StatusOr<std::unique_ptr<SteppedEpisode>> e =
      SteppedEpisode::Start(arm_, s.scene, o, CommandOf(s.frames, 0));
  ASSERT_TRUE(e.ok());
  for (int k = 1; k <= 5; ++k) ASSERT_TRUE((*e)->Step(CommandOf(s.frames, k)).ok());
  absl::StatusOr<EpisodeReport> r = (*e)->Finish();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frames.rows(), 6);
  EXPECT_FALSE(r->success);
}

TEST_F(SteppedEpisodeTest, BadCommandsAndStepsAreRefusedByName) {
  const ArmSequence& s = sequences_[0];
  EpisodeOptions o;
  o.frames = 3;
  const Proprioception home = SteppedEpisode::HomeCommand(arm_);
  Proprioception bad = home;
  bad(kGripperDim) = 120;
  EXPECT_TRUE(HasError(SteppedEpisode::Start(arm_, s.scene, o, bad).status(),
                       absl::StatusCode::kInvalidArgument, {"command[7] (gripper) = 120"}));
  absl::StatusOr<std::unique_ptr<SteppedEpisode>> e = SteppedEpisode::Start(arm_, s.scene, o, home);
  ASSERT_TRUE(e.ok());
  bad = home;
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(HasError((*e)->Step(bad).status(), absl::StatusCode::kInvalidArgument,
                       {"command[3] (joint_3) = nan", "not finite"}));
  bad = home;
  bad(1) = 1000;
  EXPECT_TRUE(HasError((*e)->Step(bad).status(), absl::StatusCode::kInvalidArgument,
                       {"command[1] (joint_1) = 1000", "limits"}));
  EXPECT_EQ((*e)->frame(), 0);  // refused steps do not advance
  ASSERT_TRUE((*e)->Step(home).ok());
  ASSERT_TRUE((*e)->Step(home).ok());
  EXPECT_TRUE(HasError((*e)->Step(home).status(), absl::StatusCode::kInvalidArgument,
                       {"frame 3", "3 frames"}));
  ASSERT_TRUE((*e)->Finish().ok());
  EXPECT_TRUE(
      HasError((*e)->Step(home).status(), absl::StatusCode::kInvalidArgument, {"finished"}));
  EXPECT_TRUE(
      HasError((*e)->Finish().status(), absl::StatusCode::kInvalidArgument, {"already finished"}));
}

TEST_F(SteppedEpisodeTest, BadPerturbationsAreRefusedByName) {
  const ArmSequence& s = sequences_[0];
  auto refuse = [&](Perturbation p, std::initializer_list<absl::string_view> parts) {
    EpisodeOptions o;
    o.perturbations = {Perturbation{}, p};
    EXPECT_TRUE(HasError(ExecutePlan(arm_, s.scene, s.frames, o).status(),
                         absl::StatusCode::kInvalidArgument, parts));
    EXPECT_TRUE(HasError(SteppedEpisode::Start(arm_, s.scene, o, CommandOf(s.frames, 0)).status(),
                         absl::StatusCode::kInvalidArgument, parts));
  };
  refuse({80, 0, 1, 0}, {"perturbations[1].frame = 80", "0..79"});
  refuse({-1, 0, 1, 0}, {"perturbations[1].frame = -1"});
  refuse({8, 2, 1, 0}, {"perturbations[1].block = 2", "0..1"});
  refuse({8, 0, 11, 0}, {"perturbations[1].dx_cm = 11"});
  refuse({8, 0, 0, std::numeric_limits<double>::infinity()}, {"perturbations[1].dy_cm = inf"});
}

}  // namespace
}  // namespace glean::sim
