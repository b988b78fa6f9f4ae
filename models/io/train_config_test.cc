#include "models/io/train_config.h"

#include <string>

#include "base/atomic_file.h"
#include "gtest/gtest.h"
#include "tests/testing/branching_config.h"

namespace glean::models {
namespace {

const std::string kValid = std::string(::glean::testing::kBranchingConfigHead) +
                           "epochs: 100\n"
                           "train_data: \"data.npy\"\n";

std::string With(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

void ExpectInvalid(const std::string& text, const std::string& needle) {
  auto c = ParseTrainConfig(text, "/cfg");
  ASSERT_FALSE(c.ok()) << "accepted: " << needle;
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find(needle), std::string::npos) << c.status();
}

TEST(TrainConfigTest, ParsesAndAppliesDefaults) {
  auto c = ParseTrainConfig(kValid, "/cfg");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->name, "tiny");
  EXPECT_EQ(c->train_data, "/cfg/data.npy");
  EXPECT_EQ(c->options.batch_shards, 2);
  EXPECT_EQ(c->progress_interval, 100);
  EXPECT_EQ(c->plan_defaults.iterations, 500);
  EXPECT_EQ(c->spec.layers[1].tau, 8);
  EXPECT_EQ(c->options.initial_frame_weight, 1);
  auto weighted =
      ParseTrainConfig(With("dropout: 0.5", "dropout: 0.5 initial_frame_weight: 20"), "/cfg");
  ASSERT_TRUE(weighted.ok()) << weighted.status();
  EXPECT_EQ(weighted->options.initial_frame_weight, 20);
}

TEST(TrainConfigTest, RejectsBadFieldsNamingThem) {
  ExpectInvalid(With("layers { neurons: 20 z_units: 2 tau: 4 meta_prior: 0.01 }\n  layers { "
                     "neurons: 10 z_units: 1 tau: 8 meta_prior: 0.005 }",
                     ""),
                "layers is empty");
  ExpectInvalid(With("tau: 8", "tau: -2"), "layer 2 tau = -2");
  ExpectInvalid(With("neurons: 20", "neurons: 0"), "layer 1 neurons = 0");
  ExpectInvalid(With("sigma: 0.005 bins: 10 }\n  dims { name: \"y\"",
                     "sigma: -1 bins: 10 }\n  dims { name: \"y\""),
                "sigma = -1");
  ExpectInvalid(
      With("min: 0 max: 1 sigma: 0.005 bins: 10 }\n}", "min: 2 max: 1 sigma: 0.005 bins: 10 }\n}"),
      "'y'");
  ExpectInvalid(With("learning_rate: 0.001", "learning_rate: 0"), "learning_rate = 0");
  ExpectInvalid(With("epochs: 100", "epochs: -5"), "epochs = -5");
  ExpectInvalid(With("epochs: 100", "epochs: 500000000"), "epochs = 500000000; need 1..10000000");
  ExpectInvalid(With("dropout: 0.5", "dropout: 1"), "dropout = 1");
  ExpectInvalid(With("dropout: 0.5", "dropout: 0.5 initial_frame_weight: 0"),
                "initial_frame_weight = 0");
  ExpectInvalid(With("dropout: 0.5", "dropout: 0.5 initial_frame_weight: nan"),
                "initial_frame_weight = nan");
  ExpectInvalid(With("train_data: \"data.npy\"", ""), "train_data is empty");
  ExpectInvalid(With("name: \"tiny\"", ""), "name is empty");
  ExpectInvalid(With("timesteps: 30", "timesteps: 1"), "timesteps = 1");
}

TEST(TrainConfigTest, RejectsANonFiniteAdamEpsilonAndPlanDefaultsBeyondThePlanLimits) {
  ExpectInvalid(With("learning_rate: 0.001", "learning_rate: 0.001 adam_epsilon: nan"),
                "adam_epsilon = nan");
  ExpectInvalid(With("learning_rate: 0.001", "learning_rate: 0.001 adam_epsilon: inf"),
                "adam_epsilon = inf");
  ExpectInvalid(With("dropout: 0.5", "dropout: 0.5 plan_defaults { candidates: 5000 }"),
                "plan_defaults.candidates = 5000");
  ExpectInvalid(With("dropout: 0.5", "dropout: 0.5 plan_defaults { rate: 7 }"),
                "plan_defaults.rate = 7");
}

TEST(TrainConfigTest, RejectsAnArchitectureWithTooManyParameters) {
  std::string layers;
  for (int l = 0; l < 16; ++l) layers += "layers { neurons: 4096 z_units: 4096 tau: 2 }\n";
  std::string dims;
  for (int d = 0; d < 140; ++d)
    dims += "dims { name: \"d\" min: 0 max: 1 sigma: 0.01 bins: 1000 }\n";
  ExpectInvalid("name: \"huge\"\narchitecture {\n" + layers + "timesteps: 30\n" + dims +
                    "}\nlearning_rate: 0.001\nepochs: 10\ntrain_data: \"data.npy\"\n",
                "parameters");
}

TEST(TrainConfigTest, ReportsTextFormatErrorsWithTheirPosition) {
  ExpectInvalid(With("epochs: 100", "epochs: lots"), "line 12 column 9");
  ExpectInvalid(With("epochs: 100", "epoch_count: 100"), "epoch_count");
}

// The small FM network of the autoregressive family's tests as a config; each test edits it.
const std::string kFm =
    "name: \"tiny_fm\"\n"
    "kind: \"fm\"\n"
    "architecture {\n"
    "  layers { neurons: 12 tau: 2 }\n"
    "  layers { neurons: 8 tau: 4 }\n"
    "  timesteps: 12\n"
    "  dims { name: \"motor\" min: 0 max: 1 sigma: 0.01 bins: 10 }\n"
    "  dims { name: \"follow\" min: 0 max: 1 sigma: 0.01 bins: 10 }\n"
    "  goal_dims: [1]\n"
    "}\n"
    "learning_rate: 0.001\n"
    "closed_loop_ratio: 0.8\n"
    "epochs: 100\n"
    "train_data: \"data.npy\"\n";

std::string Edit(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(TrainConfigTest, ParsesTheModelKindAndItsOptions) {
  auto c = ParseTrainConfig(kFm, "/cfg");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->kind, ModelKind::kFm);
  EXPECT_EQ(c->options.closed_loop_ratio, 0.8);
  EXPECT_EQ(c->options.gradient_clip_norm, 0);
  auto glean = ParseTrainConfig(kValid, "/cfg");
  EXPECT_EQ(glean->kind, ModelKind::kGlean);
  auto unset = ParseTrainConfig(Edit(kFm, "closed_loop_ratio: 0.8\n", ""), "/cfg");
  ASSERT_TRUE(unset.ok()) << unset.status();
  EXPECT_EQ(unset->options.closed_loop_ratio, 0.9);
  auto teacher = ParseTrainConfig(Edit(kFm, "0.8", "0"), "/cfg");  // explicit 0 is kept
  ASSERT_TRUE(teacher.ok()) << teacher.status();
  EXPECT_EQ(teacher->options.closed_loop_ratio, 0);
  auto si =
      ParseTrainConfig(Edit(Edit(Edit(kFm, "kind: \"fm\"", "kind: \"si\" gradient_clip_norm: 50"),
                                 "neurons: 12 tau: 2", "neurons: 12 z_units: 12 tau: 2"),
                            "neurons: 8 tau: 4", "neurons: 8 z_units: 8 tau: 4"),
                       "/cfg");
  ASSERT_TRUE(si.ok()) << si.status();
  EXPECT_EQ(si->kind, ModelKind::kSi);
  EXPECT_EQ(si->options.gradient_clip_norm, 50);
}

TEST(TrainConfigTest, RejectsBadFmAndSiFieldsNamingThem) {
  ExpectInvalid(Edit(kFm, "kind: \"fm\"", "kind: \"rnn\""), "kind = 'rnn'");
  ExpectInvalid(Edit(kFm, "0.8", "1.5"), "closed_loop_ratio = 1.5");
  ExpectInvalid(Edit(kFm, "closed_loop_ratio: 0.8", "gradient_clip_norm: -1"),
                "gradient_clip_norm = -1");
  ExpectInvalid(With("dropout: 0.5", "dropout: 0.5 closed_loop_ratio: 0.9"),
                "closed_loop_ratio applies to kind 'fm' and 'si' only");
  ExpectInvalid(With("dropout: 0.5", "dropout: 0.5 gradient_clip_norm: 50"),
                "gradient_clip_norm applies to kind 'fm' and 'si' only");
  ExpectInvalid(Edit(kFm, "closed_loop_ratio: 0.8", "initial_frame_weight: 5"),
                "initial_frame_weight applies to kind 'glean' only");
  ExpectInvalid(Edit(kFm, "neurons: 8 tau: 4", "neurons: 8 z_units: 2 tau: 4"),
                "layer 2 z_units = 2; an fm model has none");
  ExpectInvalid(Edit(kFm, "  goal_dims: [1]\n", ""), "goal_dims");
  ExpectInvalid(Edit(kFm, "timesteps: 12", "timesteps: 12 w_init: 0.1"), "w_init = 0.1");
  ExpectInvalid(Edit(kFm, "kind: \"fm\"", "kind: \"si\""), "layer 1 z_units = 0");
  ExpectInvalid(Edit(Edit(Edit(kFm, "kind: \"fm\"", "kind: \"si\""), "neurons: 12 tau: 2",
                          "neurons: 12 z_units: 12 tau: 2 meta_prior: 0.01"),
                     "neurons: 8 tau: 4", "neurons: 8 z_units: 8 tau: 4"),
                "layer 1 meta_prior = 0.01");
}

TEST(TrainConfigTest, ShippedConfigsParse) {
  for (const char* name : {"branching_weak", "branching_intermediate", "branching_strong",
                           "arm_weak", "arm_intermediate", "arm_strong", "arm_fm", "arm_si"}) {
    auto c =
        ReadTrainConfig(std::string(GLEAN_SOURCE_DIR "/models/configs/") + name + ".textproto");
    ASSERT_TRUE(c.ok()) << name << ": " << c.status();
    EXPECT_EQ(c->name, name);
  }
  auto arm = ReadTrainConfig(GLEAN_SOURCE_DIR "/models/configs/arm_intermediate.textproto");
  EXPECT_EQ(arm->epochs, 100000);
  EXPECT_EQ(arm->spec.codec.channels(), 170);
  EXPECT_EQ(arm->spec.goal_dims.size(), 9u);
  EXPECT_EQ(arm->plan_defaults.candidates, 120);
  auto fm = ReadTrainConfig(GLEAN_SOURCE_DIR "/models/configs/arm_fm.textproto");
  EXPECT_EQ(fm->kind, ModelKind::kFm);
  EXPECT_EQ(fm->epochs, 100000);
  EXPECT_EQ(fm->spec.codec.channels(), 170);
  EXPECT_EQ(fm->options.closed_loop_ratio, 0.9);
  EXPECT_EQ(fm->train_data, arm->train_data);
  auto si = ReadTrainConfig(GLEAN_SOURCE_DIR "/models/configs/arm_si.textproto");
  EXPECT_EQ(si->kind, ModelKind::kSi);
  EXPECT_EQ(si->spec.layers[0].z_units, 30);
  EXPECT_EQ(si->spec.layers[2].z_units, 10);
  EXPECT_EQ(si->options.gradient_clip_norm, 50);
  EXPECT_EQ(si->spec.goal_dims.size(), 9u);
}

}  // namespace
}  // namespace glean::models
