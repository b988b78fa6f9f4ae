#include "sweep/selection.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace glean::sweep {
namespace {

using ::testing::HasSubstr;

// Two settings of two seeds each.
glean::v1::SweepPlan TwoSettings(glean::v1::SweepCriterion criterion) {
  glean::v1::SweepPlan plan;
  plan.set_criterion(criterion);
  for (int i = 0; i < 4; ++i) {
    glean::v1::SweepTrial* t = plan.add_trials();
    t->set_index(i);
    t->set_setting(i / 2);
    t->add_meta_prior(i < 2 ? 0.001 : 0.01);
    t->set_seed(i % 2);
  }
  return plan;
}

glean::v1::SweepTrialResult Result(int index, double rmse, double gd, int successes = 0) {
  glean::v1::SweepTrialResult r;
  r.set_index(index);
  r.set_rmse(rmse);
  r.set_gd(gd);
  r.set_successes(successes);
  r.set_episodes(10);
  return r;
}

TEST(SelectWinnerTest, LowestMeanRmseWinsNotTheSingleBestTrial) {
  // Setting 0 has the best single trial (0.020) but the worse mean (0.040 vs 0.030).
  const auto plan = TwoSettings(glean::v1::LOWEST_RMSE);
  auto sel = SelectWinner(plan, {Result(0, 0.020, 1e-4), Result(1, 0.060, 1e-4),
                                 Result(2, 0.031, 2e-4), Result(3, 0.029, 3e-4)});
  ASSERT_TRUE(sel.ok()) << sel.status();
  EXPECT_EQ(sel->winner_setting, 1);
  EXPECT_EQ(sel->winner_trial, 3);
  EXPECT_NEAR(sel->settings[0].rmse_mean(), 0.040, 1e-12);
  EXPECT_NEAR(sel->settings[1].rmse_sd(), 0.0014142135623730963, 1e-12);
  EXPECT_EQ(sel->settings[0].best_trial(), 0);
  EXPECT_THAT(sel->why, HasSubstr("setting 1 (w = (0.01), w_I = 0)"));
  EXPECT_THAT(sel->why, HasSubstr("next best setting 0"));
  EXPECT_THAT(sel->criterion, HasSubstr("lowest mean validation RMSE"));
}

TEST(SelectWinnerTest, OtherCriteriaOrderByTheirFigure) {
  const std::vector<glean::v1::SweepTrialResult> results = {
      Result(0, 0.02, 1e-5, 2), Result(1, 0.02, 1e-5, 3), Result(2, 0.01, 1e-3, 8),
      Result(3, 0.01, 1e-3, 9)};
  auto by_gd = SelectWinner(TwoSettings(glean::v1::LOWEST_GD), results);
  ASSERT_TRUE(by_gd.ok());
  EXPECT_EQ(by_gd->winner_setting, 0);
  auto by_success = SelectWinner(TwoSettings(glean::v1::HIGHEST_SUCCESS), results);
  ASSERT_TRUE(by_success.ok());
  EXPECT_EQ(by_success->winner_setting, 1);
  EXPECT_EQ(by_success->winner_trial, 3);
  EXPECT_NEAR(by_success->settings[1].success_rate(), 0.85, 1e-12);
}

TEST(SelectWinnerTest, NamesTheTrialsWithoutAResult) {
  auto sel = SelectWinner(TwoSettings(glean::v1::LOWEST_RMSE), {Result(0, 1, 1), Result(2, 1, 1)});
  EXPECT_EQ(sel.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(sel.status().message(), HasSubstr("no result for trials 1, 3"));
}

}  // namespace
}  // namespace glean::sweep
