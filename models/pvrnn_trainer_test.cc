#include "models/pvrnn_trainer.h"

#include <atomic>
#include <chrono>
#include <cstdio>

#include "gtest/gtest.h"
#include "models/dataset.h"
#include "models/reference_specs.h"

namespace glean::models {
namespace {

std::vector<MatR<double>> TrainingTargets(const NetworkSpec& spec) {
  auto data = LoadDataset(GLEAN_SOURCE_DIR "/data/branching_path/train/path_2g_60_softmax10.npy",
                          spec.codec, spec.timesteps);
  EXPECT_TRUE(data.ok()) << data.status();
  return data->encoded;
}

std::unique_ptr<PvrnnTrainer> MakeTrainer(const NetworkSpec& spec, const TrainOptions& options,
                                          const std::vector<MatR<double>>& targets) {
  auto t =
      PvrnnTrainer::Create(spec, options, targets, InitialState(spec, targets.size(), options));
  EXPECT_TRUE(t.ok()) << t.status();
  return *std::move(t);
}

bool SameState(const TrainingState& a, const TrainingState& b) {
  if (a.epoch != b.epoch || a.weights != b.weights) return false;
  for (size_t l = 0; l < a.a.size(); ++l) {
    if (a.a[l] != b.a[l]) return false;
  }
  return a.weights_adam.m() == b.weights_adam.m() && a.weights_adam.v() == b.weights_adam.v();
}

TEST(TrainerTest, ReconstructionFallsOnTheBranchingData) {
  const NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  const auto targets = TrainingTargets(spec);
  TrainOptions options;
  options.seed = 3;
  auto trainer = MakeTrainer(spec, options, targets);
  const double before = trainer->Evaluate().reconstruction;
  for (int e = 0; e < 400; ++e) trainer->RunEpoch();
  const double after = trainer->Evaluate().reconstruction;
  std::printf("reconstruction/T: %.4f at epoch 0, %.4f after 400 epochs\n", before, after);
  // Measured with seed 3: 10.39 before and 3.89 after 400 epochs.
  EXPECT_GT(before, 8.0);
  EXPECT_LT(after, 4.5);
}

TEST(TrainerTest, ResultsDoNotDependOnTheThreadCount) {
  const NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  const auto targets = TrainingTargets(spec);
  TrainOptions one, two;
  one.threads = 1;
  two.threads = 2;
  auto a = MakeTrainer(spec, one, targets), b = MakeTrainer(spec, two, targets);
  for (int e = 0; e < 20; ++e) {
    a->RunEpoch();
    b->RunEpoch();
  }
  EXPECT_TRUE(SameState(a->state(), b->state()));
}

TEST(TrainerTest, SeedsAreReproducibleAndDistinct) {
  const NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  const auto targets = TrainingTargets(spec);
  TrainOptions s1, s2;
  s1.seed = 1;
  s2.seed = 2;
  auto a = MakeTrainer(spec, s1, targets), b = MakeTrainer(spec, s1, targets),
       c = MakeTrainer(spec, s2, targets);
  for (int e = 0; e < 10; ++e) {
    a->RunEpoch();
    b->RunEpoch();
    c->RunEpoch();
  }
  EXPECT_TRUE(SameState(a->state(), b->state()));
  EXPECT_FALSE(SameState(a->state(), c->state()));
}

TEST(TrainerTest, ContinuingFromAStateIsBitIdentical) {
  const NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  const auto targets = TrainingTargets(spec);
  TrainOptions options;
  options.seed = 5;
  auto whole = MakeTrainer(spec, options, targets);
  for (int e = 0; e < 30; ++e) whole->RunEpoch();
  auto first = MakeTrainer(spec, options, targets);
  for (int e = 0; e < 15; ++e) first->RunEpoch();
  auto second = PvrnnTrainer::Create(spec, options, targets, first->state());
  ASSERT_TRUE(second.ok());
  for (int e = 0; e < 15; ++e) (*second)->RunEpoch();
  EXPECT_TRUE(SameState(whole->state(), (*second)->state()));
}

// A stop seen inside an epoch drops it whole: the state (Adam's step counts too) is as before,
// so the next epoch is the one an uninterrupted run takes.
TEST(TrainerTest, AStoppedEpochLeavesTheStateAsItWas) {
  const NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  const auto targets = TrainingTargets(spec);
  TrainOptions options;
  options.seed = 5;
  auto whole = MakeTrainer(spec, options, targets);
  for (int e = 0; e < 3; ++e) whole->RunEpoch();
  auto stopped = MakeTrainer(spec, options, targets);
  for (int e = 0; e < 2; ++e) stopped->RunEpoch();
  const std::atomic<bool> stop(true), go(false);
  EXPECT_FALSE(stopped->RunEpochUnlessStopped(stop).has_value());
  EXPECT_EQ(stopped->state().epoch, 2);
  EXPECT_EQ(stopped->state().a_adam.step(), 2);
  EXPECT_EQ(stopped->state().weights_adam.step(), 2);
  EXPECT_TRUE(stopped->RunEpochUnlessStopped(go).has_value());
  EXPECT_TRUE(SameState(whole->state(), stopped->state()));
  EXPECT_EQ(whole->state().a_adam.m(), stopped->state().a_adam.m());
}

TEST(TrainerTest, InitialFrameWeightScalesOnlyTheFirstFrameInTraining) {
  const NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  const auto targets = TrainingTargets(spec);
  auto reconstruction = [&](double weight, bool train) {
    TrainOptions options;
    options.dropout = 0;  // every frame counts, so the epochs differ only by the weight
    options.initial_frame_weight = weight;
    auto t = MakeTrainer(spec, options, targets);
    return train ? t->RunEpoch().reconstruction : t->Evaluate().reconstruction;
  };
  const double r1 = reconstruction(1, true), r2 = reconstruction(2, true),
               r5 = reconstruction(5, true);
  // REC(w) = REC(1) + (w - 1) E_0 with E_0 > 0, the first frame's error.
  const double first_frame = r2 - r1;
  EXPECT_GT(first_frame, 0.01 * r1);
  EXPECT_LT(first_frame, r1);
  EXPECT_NEAR(r5 - r1, 4 * first_frame, 1e-4 * r5);
  // The test form stays the reference's unweighted loss.
  EXPECT_EQ(reconstruction(5, false), reconstruction(1, false));

  TrainOptions bad;
  bad.initial_frame_weight = -1;
  auto t = PvrnnTrainer::Create(spec, bad, targets, InitialState(spec, 60, bad));
  EXPECT_NE(t.status().message().find("initial_frame_weight = -1"), std::string::npos)
      << t.status();
}

// The PV-RNN clips as every family does, in the training loop: a bound above the gradient's
// norm changes nothing, a tiny one all but stops the first step.
TEST(TrainerTest, ClipsByTheGlobalNormWhenAsked) {
  const NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  const auto targets = TrainingTargets(spec);
  TrainOptions options;
  options.seed = 5;
  auto first_step = [&](double clip) {
    options.gradient_clip_norm = clip;
    auto t = MakeTrainer(spec, options, targets);
    t->RunEpoch();
    return t;
  };
  const auto plain = first_step(0), loose = first_step(1e9), tight = first_step(1e-6);
  EXPECT_TRUE(SameState(plain->state(), loose->state()));
  const VecX<float> start = InitialState(spec, 60, options).weights;
  const double plain_step = (plain->state().weights - start).norm();
  const double tight_step = (tight->state().weights - start).norm();
  EXPECT_GT(plain_step, 0);
  EXPECT_LT(tight_step, 0.01 * plain_step);

  options.gradient_clip_norm = -1;
  auto bad = PvrnnTrainer::Create(spec, options, targets, InitialState(spec, 60, options));
  EXPECT_NE(bad.status().message().find("gradient_clip_norm = -1"), std::string::npos)
      << bad.status();
}

TEST(TrainerTest, RejectsAStateThatDoesNotFit) {
  const NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  const auto targets = TrainingTargets(spec);
  TrainOptions options;
  TrainingState state = InitialState(spec, 59, options);
  auto t = PvrnnTrainer::Create(spec, options, targets, state);
  EXPECT_EQ(t.status().code(), absl::StatusCode::kInvalidArgument);
  options.batch_shards = 0;
  t = PvrnnTrainer::Create(spec, options, targets, InitialState(spec, 60, options));
  EXPECT_NE(t.status().message().find("batch_shards"), std::string::npos);
}

}  // namespace
}  // namespace glean::models
