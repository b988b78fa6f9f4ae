#include "sweep/sweep_directory.h"

#include <unistd.h>

#include <set>

#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "models/csv.h"
#include "models/dataset.h"
#include "models/io/model_file.h"
#include "models/io/train_config.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/tiny_sweep.h"

namespace glean::sweep {
namespace {

using ::glean::testing::MakeTempDir;
using ::testing::HasSubstr;

class SweepDirectoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("sweep_directory_test.");
    const std::string base =
        absl::StrCat(GLEAN_SOURCE_DIR, "/models/configs/branching_intermediate.textproto");
    ASSERT_TRUE(WriteFileAtomically(dir_ + "/sweep.textproto",
                                    absl::StrCat("name: 'tiny'\nbase_config: '", base,
                                                 "'\nmeta_prior { grid { values: 0.001 values: "
                                                 "0.01 } }\nseeds: 0\nseeds: 1\nepochs: 20\n"
                                                 "validation { sequences: 12 seed: 5 }\n"))
                    .ok());
  }
  SweepRequest Request() const { return {dir_ + "/sweep.textproto", dir_ + "/out", "", false}; }

  std::string dir_;
};

TEST(ValidationIndicesTest, SortedDistinctAndAPureFunctionOfTheSeed) {
  const std::vector<int> a = ValidationIndices(60, 12, 5);
  EXPECT_EQ(a, ValidationIndices(60, 12, 5));
  EXPECT_NE(a, ValidationIndices(60, 12, 6));
  ASSERT_EQ(a.size(), 12u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::set<int>(a.begin(), a.end()).size(), 12u);
  EXPECT_GE(a.front(), 0);
  EXPECT_LT(a.back(), 60);
}

TEST_F(SweepDirectoryTest, HoldsOutTheValidationSequencesAndWritesEachTrialsConfig) {
  auto plan = PrepareSweep(Request());
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->trials_size(), 4);
  EXPECT_EQ(plan->sequences(), 60);
  EXPECT_EQ(plan->validation_sequences_size(), 12);
  EXPECT_EQ(plan->criterion(), glean::v1::LOWEST_RMSE);
  EXPECT_THAT(plan->id(), ::testing::StartsWith("tiny-"));

  const std::string out = dir_ + "/out";
  auto trial = models::ReadTrainConfig(TrialConfigPath(out, 3));
  ASSERT_TRUE(trial.ok()) << trial.status();
  EXPECT_EQ(trial->epochs, 20);
  EXPECT_EQ(trial->options.seed, 1u);
  EXPECT_EQ(trial->spec.layers[0].w, 0.01);
  EXPECT_EQ(trial->spec.layers[1].w, 0.005);
  auto train = models::LoadDataset(trial->train_data, trial->spec.codec, trial->spec.timesteps);
  ASSERT_TRUE(train.ok()) << train.status();
  EXPECT_EQ(train->encoded.size(), 48u);

  // The held-out sequences are the original ones, and none of them is in the training split.
  auto all = models::LoadDataset(plan->train_data(), trial->spec.codec, trial->spec.timesteps);
  ASSERT_TRUE(all.ok());
  auto validation = models::ReadSequencesCsv(ValidationPath(out));
  ASSERT_TRUE(validation.ok()) << validation.status();
  ASSERT_EQ(validation->size(), 12u);
  for (int v = 0; v < 12; ++v) {
    const int original = plan->validation_sequences(v);
    EXPECT_LT((((*validation)[v]) - all->raw[original]).cwiseAbs().maxCoeff(), 1e-12);
    for (const auto& kept : train->encoded) {
      EXPECT_GT((kept - all->encoded[original]).cwiseAbs().maxCoeff(), 0) << original;
    }
  }
}

TEST_F(SweepDirectoryTest, ADirectoryWithASweepIsContinuedOnlyWithResumeAndOnlyTheSameSweep) {
  auto first = PrepareSweep(Request());
  ASSERT_TRUE(first.ok()) << first.status();
  auto again = PrepareSweep(Request());
  EXPECT_EQ(again.status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_THAT(again.status().message(), HasSubstr("--resume continues it"));
  SweepRequest resume = Request();
  resume.resume = true;
  auto resumed = PrepareSweep(resume);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ(resumed->id(), first->id());

  auto text = ReadFile(dir_ + "/sweep.textproto");
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/sweep.textproto", *text + "seeds: 2\n").ok());
  auto changed = PrepareSweep(resume);
  EXPECT_EQ(changed.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(changed.status().message(), HasSubstr(absl::StrCat("holds sweep ", first->id())));
}

TEST(SweepResumeTest, ASweepScoredInGleanSimResumesOnlyWithSim) {
  const std::string dir = MakeTempDir("sweep_resume_test.");
  // The default criterion: success in glean-sim with --sim, RMSE without.
  const std::string config = dir + "/arm.textproto";
  ASSERT_TRUE(WriteFileAtomically(config, std::string(testing::kArmSweepHead) +
                                              "meta_prior { grid { values: [0.0008] } }\n"
                                              "validation { sequences: 20 }\n")
                  .ok());
  const std::string out = dir + "/out";
  auto first = PrepareSweep({config, out, "127.0.0.1:1", false});
  ASSERT_TRUE(first.ok()) << first.status();
  auto offline = PrepareSweep({config, out, "", true});
  EXPECT_EQ(offline.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(offline.status().message(),
              HasSubstr("scored in glean-sim; resume it with --sim HOST:PORT"));
  auto elsewhere = PrepareSweep({config, out, "127.0.0.1:2", true});
  ASSERT_TRUE(elsewhere.ok()) << elsewhere.status();
  EXPECT_EQ(elsewhere->id(), first->id());
  EXPECT_EQ(ReadSweepPlan(out)->sim_address(), "127.0.0.1:2");
}

TEST_F(SweepDirectoryTest, RefusesAConfigThatCannotBeSweptNamingTheField) {
  auto text = ReadFile(dir_ + "/sweep.textproto");
  std::string all_held_out = *text;
  all_held_out.replace(all_held_out.find("sequences: 12"), 13, "sequences: 60");
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/sweep.textproto", all_held_out).ok());
  EXPECT_THAT(PrepareSweep(Request()).status().message(),
              HasSubstr("holds out 60 of 60 sequences"));
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/sweep.textproto", "name: 'a b'").ok());
  EXPECT_THAT(PrepareSweep(Request()).status().message(), HasSubstr("name 'a b'"));
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/sweep.textproto", "name: 'x' bogus: 1").ok());
  EXPECT_THAT(PrepareSweep(Request()).status().message(), HasSubstr("line 1 column"));
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/sweep.textproto",
                                  *text + "scoring { criterion: HIGHEST_SUCCESS }\n")
                  .ok());
  EXPECT_THAT(PrepareSweep(Request()).status().message(), HasSubstr("needs --sim"));
  SweepRequest with_sim = Request();
  with_sim.sim_address = "127.0.0.1:1";
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/sweep.textproto", *text).ok());
  EXPECT_THAT(PrepareSweep(with_sim).status().message(),
              HasSubstr("declares 2 dims; glean-sim executes the arm's 17"));
}

TEST(ShippedSweepTest, TheShippedWinnerRecordsTheSweepItsConfigMakes) {
  const std::string dir = MakeTempDir("sweep_shipped_test.");
  auto plan = PrepareSweep(
      {GLEAN_SOURCE_DIR "/models/configs/sweeps/branching_meta_prior.textproto", dir, "", false});
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->trials_size(), 21);
  auto model =
      models::ReadModelFile(GLEAN_SOURCE_DIR "/model_repository/branching_swept/1/model.pb");
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->provenance.sweep.sweep_id, plan->id());
  const glean::v1::SweepTrial& trial = plan->trials(model->provenance.sweep.trial);
  EXPECT_EQ(model->spec.layers[0].w, trial.meta_prior(0));
  EXPECT_EQ(model->spec.layers[1].w, trial.meta_prior(1));
  EXPECT_EQ(model->provenance.seed, trial.seed());
  EXPECT_EQ(model->sequences, 48);
}

TEST(ShippedSweepTest, TheShippedArmRefitRecordsTheSweepAndTheTrialItRefits) {
  const std::string dir = MakeTempDir("sweep_shipped_test.");
  // Scored in glean-sim: the id says so, wherever the simulator listened.
  auto plan =
      PrepareSweep({GLEAN_SOURCE_DIR "/models/configs/sweeps/arm_refspread_meta_prior.textproto",
                    dir, "127.0.0.1:1", false});
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->trials_size(), 4);
  auto model =
      models::ReadModelFile(GLEAN_SOURCE_DIR "/model_repository/arm_refspread_swept/1/model.pb");
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->provenance.sweep.sweep_id, plan->id());
  EXPECT_TRUE(model->provenance.sweep.refit);
  const glean::v1::SweepTrial& trial = plan->trials(model->provenance.sweep.trial);
  for (int l = 0; l < 3; ++l) EXPECT_EQ(model->spec.layers[l].w, trial.meta_prior(l));
  EXPECT_EQ(model->provenance.seed, trial.seed());
  EXPECT_EQ(model->sequences, plan->sequences());
  EXPECT_EQ(model->provenance.epochs, 100000);
}

}  // namespace
}  // namespace glean::sweep
