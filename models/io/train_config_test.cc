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
  ExpectInvalid(With("dropout: 0.5", "dropout: 1"), "dropout = 1");
  ExpectInvalid(With("train_data: \"data.npy\"", ""), "train_data is empty");
  ExpectInvalid(With("name: \"tiny\"", ""), "name is empty");
  ExpectInvalid(With("timesteps: 30", "timesteps: 1"), "timesteps = 1");
}

TEST(TrainConfigTest, ReportsTextFormatErrorsWithTheirPosition) {
  ExpectInvalid(With("epochs: 100", "epochs: lots"), "line 12 column 9");
  ExpectInvalid(With("epochs: 100", "epoch_count: 100"), "epoch_count");
}

TEST(TrainConfigTest, ShippedConfigsParse) {
  for (const char* name : {"branching_weak", "branching_intermediate", "branching_strong",
                           "arm_weak", "arm_intermediate", "arm_strong"}) {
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
}

}  // namespace
}  // namespace glean::models
