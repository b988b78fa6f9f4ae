#include "models/autoregressive_trainer.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "models/autoregressive_test_data.h"
#include "models/training.h"

namespace glean::models {
namespace {

constexpr int kTrainingSequences = 8;

std::unique_ptr<AutoregressiveTrainer> MakeTrainer(ModelKind kind, const TrainOptions& options) {
  const NetworkSpec spec = SmallAutoregressiveSpec(kind);
  const auto targets = EncodeAll(spec, SmallAutoregressiveData(spec, kTrainingSequences));
  auto t = AutoregressiveTrainer::Create(
      kind, spec, options, targets,
      AutoregressiveInitialState(kind, spec, kTrainingSequences, options));
  EXPECT_TRUE(t.ok()) << t.status();
  return *std::move(t);
}

bool SameState(const TrainingState& a, const TrainingState& b) {
  if (a.epoch != b.epoch || a.weights != b.weights || a.a.size() != b.a.size()) return false;
  for (size_t l = 0; l < a.a.size(); ++l) {
    if (a.a[l] != b.a[l]) return false;
  }
  return a.weights_adam.m() == b.weights_adam.m() && a.weights_adam.v() == b.weights_adam.v() &&
         a.a_adam.m() == b.a_adam.m() && a.a_adam.v() == b.a_adam.v();
}

class AutoregressiveTrainerTest : public ::testing::TestWithParam<ModelKind> {};

TEST_P(AutoregressiveTrainerTest, ReconstructionFalls) {
  TrainOptions options;
  options.seed = 3;
  options.learning_rate = 0.01;
  options.dropout = 0;
  options.gradient_clip_norm = GetParam() == ModelKind::kSi ? 50 : 0;
  auto trainer = MakeTrainer(GetParam(), options);
  const double before = trainer->Evaluate().reconstruction;
  for (int e = 0; e < 300; ++e) trainer->RunEpoch();
  const EpochLoss after = trainer->Evaluate();
  std::printf("%s reconstruction/T: %.4f at epoch 0, %.4f after 300 epochs\n",
              ModelKindName(GetParam()), before, after.reconstruction);
  // Measured: fm 1.007 -> 0.019, si 1.084 -> 0.073.
  EXPECT_LT(after.reconstruction, 0.5 * before);
  EXPECT_EQ(after.complexity.size(), GetParam() == ModelKind::kSi ? 3u : 0u);
  for (double c : after.complexity) EXPECT_GT(c, 0);
}

TEST_P(AutoregressiveTrainerTest, SeededRunsAreReproducibleAndDoNotDependOnThreads) {
  TrainOptions one, two, other;
  one.seed = two.seed = 1;
  one.threads = 1;
  two.threads = 2;
  other.seed = 2;
  for (TrainOptions* o : {&one, &two, &other}) o->gradient_clip_norm = 0.5;  // clipping active
  auto a = MakeTrainer(GetParam(), one), b = MakeTrainer(GetParam(), two),
       c = MakeTrainer(GetParam(), other);
  for (int e = 0; e < 20; ++e) {
    a->RunEpoch();
    b->RunEpoch();
    c->RunEpoch();
  }
  EXPECT_GT(a->last_gradient_norm(), 0.5);
  EXPECT_TRUE(SameState(a->state(), b->state()));
  EXPECT_FALSE(SameState(a->state(), c->state()));
}

TEST_P(AutoregressiveTrainerTest, ContinuingFromAStateIsBitIdentical) {
  TrainOptions options;
  options.seed = 5;
  auto whole = MakeTrainer(GetParam(), options);
  for (int e = 0; e < 30; ++e) whole->RunEpoch();
  auto first = MakeTrainer(GetParam(), options);
  for (int e = 0; e < 15; ++e) first->RunEpoch();
  const NetworkSpec spec = SmallAutoregressiveSpec(GetParam());
  auto second = CreateTrainer(GetParam(), spec, options,
                              EncodeAll(spec, SmallAutoregressiveData(spec, kTrainingSequences)),
                              first->state());
  ASSERT_TRUE(second.ok()) << second.status();
  for (int e = 0; e < 15; ++e) (*second)->RunEpoch();
  EXPECT_TRUE(SameState(whole->state(), (*second)->state()));
}

// A stop seen inside an epoch drops it whole: the state is as before, Adam's step counts too.
TEST_P(AutoregressiveTrainerTest, AStoppedEpochLeavesTheStateAsItWas) {
  TrainOptions options;
  options.seed = 5;
  auto whole = MakeTrainer(GetParam(), options);
  for (int e = 0; e < 3; ++e) whole->RunEpoch();
  auto stopped = MakeTrainer(GetParam(), options);
  for (int e = 0; e < 2; ++e) stopped->RunEpoch();
  const std::atomic<bool> stop(true), go(false);
  EXPECT_FALSE(stopped->RunEpochUnlessStopped(stop).has_value());
  EXPECT_EQ(stopped->state().epoch, 2);
  EXPECT_EQ(stopped->state().weights_adam.step(), 2);
  EXPECT_TRUE(stopped->RunEpochUnlessStopped(go).has_value());
  EXPECT_TRUE(SameState(whole->state(), stopped->state()));
}

// The gradient the trainer hands to Adam, clipped or not, against central finite differences in
// float64 of the same epoch's loss (the same inputs, noise and blend), clipped by the same rule.
TEST_P(AutoregressiveTrainerTest, ClippedGradientMatchesFiniteDifferences) {
  const ModelKind kind = GetParam();
  const NetworkSpec spec = SmallAutoregressiveSpec(kind);
  const auto targets = EncodeAll(spec, SmallAutoregressiveData(spec, kTrainingSequences));
  const AutoregressiveLayout layout(kind, spec);
  TrainOptions options;
  options.seed = 4;
  options.dropout = 0.5;
  options.closed_loop_ratio = 0.8;
  const TrainingState start = AutoregressiveInitialState(kind, spec, kTrainingSequences, options);

  AutoregressiveInputs<double> in;
  SetTrainingInputs(kind, spec, options.closed_loop_ratio, targets, 0, kTrainingSequences, &in);
  SetEpochDraws(kind, spec, options, 0, kTrainingSequences, 0, true, &in);
  std::vector<double> w(start.weights.data(), start.weights.data() + start.weights.size());
  std::vector<MatR<double>> a;  // per layer [2Z, sequences]; A starts at 0
  for (const MatR<float>& al : start.a) a.push_back(al.transpose().cast<double>());
  auto loss = [&]() {
    in.a = a;
    AutoregressiveFused<double> fused;
    fused.Compute(kind, spec, layout, w.data());
    AutoregressiveKernel<double> kernel(kind, spec, layout, kTrainingSequences);
    kernel.Forward(w.data(), fused, in);
    double total = kernel.loss().reconstruction;
    for (double r : kernel.loss().complexity) total -= r;
    return total;
  };
  const double h = 1e-6;
  auto numeric = [&](double* v) {
    const double old = *v;
    *v = old + h;
    const double plus = loss();
    *v = old - h;
    const double minus = loss();
    *v = old;
    return (plus - minus) / (2 * h);
  };
  std::vector<double> gw(w.size());
  for (size_t i = 0; i < w.size(); ++i) gw[i] = numeric(&w[i]);
  std::vector<MatR<double>> ga = a;
  for (size_t l = 0; l < a.size(); ++l) {
    for (Eigen::Index i = 0; i < a[l].size(); ++i) ga[l].data()[i] = numeric(&a[l].data()[i]);
  }
  double sum = 0;
  for (double g : gw) sum += g * g;
  for (const MatR<double>& g : ga) sum += g.squaredNorm();
  const double norm = std::sqrt(sum);

  for (const double clip : {0.0, 0.25 * norm}) {
    options.gradient_clip_norm = clip;
    auto trainer = AutoregressiveTrainer::Create(kind, spec, options, targets, start);
    ASSERT_TRUE(trainer.ok()) << trainer.status();
    (*trainer)->RunEpoch();
    EXPECT_NEAR((*trainer)->last_gradient_norm(), norm, 1e-4 * norm);
    const double scale = clip > 0 ? clip / norm : 1.0;
    const VecX<float>& tw = (*trainer)->weight_gradient();
    double worst = 0;
    for (const TensorSlot& t : layout.slots()) {
      for (int i = 0; i < t.size(); ++i) {
        const double expected = scale * gw[t.offset + i];
        EXPECT_NEAR(tw[t.offset + i], expected, 2e-5 * scale * norm + 1e-4 * std::abs(expected))
            << t.name << "[" << i << "] clip " << clip;
        if (std::abs(expected) > 1e-3 * scale * norm)
          worst = std::max(worst, std::abs(tw[t.offset + i] - expected) / std::abs(expected));
      }
    }
    for (size_t l = 0; l < ga.size(); ++l) {
      const MatR<float>& ta = (*trainer)->a_gradient()[l];  // [sequences, 2Z]
      for (int n = 0; n < kTrainingSequences; ++n) {
        for (int j = 0; j < ta.cols(); ++j) {
          const double expected = scale * ga[l](j, n);
          EXPECT_NEAR(ta(n, j), expected, 2e-5 * scale * norm + 1e-4 * std::abs(expected))
              << "A layer " << l + 1 << " sequence " << n << " unit " << j;
        }
      }
    }
    std::printf("%s clip %.3g (norm %.3g): max relative error of the float trainer %.2e\n",
                ModelKindName(kind), clip, norm, worst);
  }
}

TEST_P(AutoregressiveTrainerTest, RejectsBadOptionsAndStates) {
  const ModelKind kind = GetParam();
  const NetworkSpec spec = SmallAutoregressiveSpec(kind);
  const auto targets = EncodeAll(spec, SmallAutoregressiveData(spec, kTrainingSequences));
  TrainOptions options;
  auto expect_error = [&](const TrainOptions& o, const TrainingState& s, const std::string& what) {
    auto t = AutoregressiveTrainer::Create(kind, spec, o, targets, s);
    ASSERT_FALSE(t.ok()) << what;
    EXPECT_EQ(t.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(t.status().message().find(what), std::string::npos) << t.status();
  };
  const TrainingState good = AutoregressiveInitialState(kind, spec, kTrainingSequences, options);
  TrainOptions bad = options;
  bad.closed_loop_ratio = 1.5;
  expect_error(bad, good, "closed_loop_ratio = 1.5");
  bad = options;
  bad.gradient_clip_norm = -1;
  expect_error(bad, good, "gradient_clip_norm = -1");
  if (kind == ModelKind::kSi) {  // FM's state does not depend on the sequences
    expect_error(options, AutoregressiveInitialState(kind, spec, kTrainingSequences - 1, options),
                 "state");
  }
  expect_error(options,
               InitialStateFor(ModelKind::kGlean, SmallAutoregressiveSpec(ModelKind::kSi),
                               kTrainingSequences, options),
               "state");
}

INSTANTIATE_TEST_SUITE_P(Kinds, AutoregressiveTrainerTest,
                         ::testing::Values(ModelKind::kFm, ModelKind::kSi),
                         [](const auto& info) { return std::string(ModelKindName(info.param)); });

TEST(AutoregressiveSpecTest, ValidationNamesTheField) {
  NetworkSpec fm = SmallAutoregressiveSpec(ModelKind::kFm);
  EXPECT_TRUE(fm.Validate(ModelKind::kFm).ok()) << fm.Validate(ModelKind::kFm);
  // An fm architecture is no PV-RNN (no z units), and the other way round.
  EXPECT_NE(fm.Validate().message().find("layer 1 z_units = 0"), std::string::npos);
  NetworkSpec s = fm;
  s.layers[1].z_units = 2;
  EXPECT_NE(s.Validate(ModelKind::kFm).message().find("layer 2 z_units = 2"), std::string::npos);
  s = fm;
  s.goal_dims.clear();
  EXPECT_NE(s.Validate(ModelKind::kFm).message().find("goal_dims"), std::string::npos);
  s = fm;
  s.goal_dims = {0, 1, 2};
  EXPECT_NE(s.Validate(ModelKind::kFm).message().find("goal_dims"), std::string::npos);
  s = fm;
  s.w_init = 0.1;
  EXPECT_NE(s.Validate(ModelKind::kFm).message().find("w_init = 0.1"), std::string::npos);
  NetworkSpec si = SmallAutoregressiveSpec(ModelKind::kSi);
  EXPECT_TRUE(si.Validate(ModelKind::kSi).ok()) << si.Validate(ModelKind::kSi);
  s = si;
  s.layers[2].z_units = 1;
  EXPECT_NE(s.Validate(ModelKind::kSi).message().find("layer 3 z_units = 1"), std::string::npos);
  s = si;
  s.layers[0].w = 0.001;
  EXPECT_NE(s.Validate(ModelKind::kSi).message().find("layer 1 meta_prior = 0.001"),
            std::string::npos);
  EXPECT_EQ(ParseModelKind("rnn", "kind").status().message(),
            "kind = 'rnn'; need 'glean', 'fm' or 'si'");
}

}  // namespace
}  // namespace glean::models
