// The online planner (models/online_planner.h) on the shipped networks: its first step is the
// offline plan, it is deterministic, it follows what it observes, it refuses bad observations
// and options by name, and the baselines run the same loop.
#include "models/online_planner.h"

#include <cmath>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "models/csv.h"
#include "models/plan.h"
#include "tests/testing/shipped_models.h"

namespace glean::models {
namespace {

using testing::ShippedModel;

Trajectory TestSequence(const Model& model, int index) {
  return testing::BranchingTestSequence(model, index);
}

OnlinePlanOptions Quick(const Model& model) {
  OnlinePlanOptions o;
  o.first = DefaultPlanOptions(model);
  o.first.iterations = 100;
  o.first.candidates = 12;
  o.first.seed = 4;
  o.step_iterations = 10;
  o.step_candidates = 2;
  return o;
}

VecX<double> Row(const Trajectory& t, int k) { return t.row(k).transpose(); }

VecX<double> GoalOf(const Model& model, const Trajectory& truth) {
  const int last = static_cast<int>(truth.rows()) - 1;
  if (model.spec.goal_dims.empty()) return Row(truth, last);
  VecX<double> goal(model.spec.goal_dims.size());
  for (size_t g = 0; g < model.spec.goal_dims.size(); ++g)
    goal[g] = truth(last, model.spec.goal_dims[g]);
  return goal;
}

TEST(OnlinePlannerTest, FirstStepIsTheOfflinePlan) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 0);
  const OnlinePlanOptions o = Quick(model);
  auto online = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, PlanLimits());
  ASSERT_TRUE(online.ok()) << online.status();
  auto offline = Plan(model, Row(truth, 0), GoalOf(model, truth), o.first);
  ASSERT_TRUE(offline.ok()) << offline.status();
  EXPECT_EQ((*online)->last().frame, 0);
  EXPECT_EQ((*online)->last().result.plan, offline->plan);
  EXPECT_EQ((*online)->last().result.loss, offline->loss);
  EXPECT_EQ((*online)->last().result.iterations, o.first.iterations);
}

TEST(OnlinePlannerTest, SameSeedAndObservationsGiveTheSamePlans) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 10);
  auto a = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), Quick(model), {});
  auto b = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), Quick(model), {});
  ASSERT_TRUE(a.ok() && b.ok());
  for (int k = 1; k < 6; ++k) {
    auto sa = (*a)->Observe(Row(truth, k));
    auto sb = (*b)->Observe(Row(truth, k));
    ASSERT_TRUE(sa.ok() && sb.ok()) << sa.status() << sb.status();
    EXPECT_EQ(sa->frame, k);
    EXPECT_EQ(sa->result.plan, sb->result.plan) << "step " << k;
    EXPECT_EQ(sa->result.iterations, 10);
  }
}

// Observing a demonstration frame by frame, the plan comes to reconstruct what was observed
// and still plans for the goal.
TEST(OnlinePlannerTest, FollowsTheObservedFramesToTheGoal) {
  const Model model = ShippedModel("branching_intermediate");
  const int T = model.spec.timesteps;
  const Trajectory truth = TestSequence(model, 0);
  OnlinePlanOptions o = Quick(model);
  o.step_iterations = 30;
  auto planner = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
  ASSERT_TRUE(planner.ok()) << planner.status();
  const Trajectory first_plan = (*planner)->last().result.plan;
  // How far the first plan's frames 1..10 are from the demonstration.
  double first_error = 0;
  for (int k = 1; k <= 10; ++k) first_error += (first_plan.row(k) - truth.row(k)).norm();
  for (int k = 1; k <= 10; ++k) ASSERT_TRUE((*planner)->Observe(Row(truth, k)).ok());
  const OnlineStep& step = (*planner)->last();
  double error = 0;
  for (int k = 1; k <= 10; ++k) error += (step.result.plan.row(k) - truth.row(k)).norm();
  EXPECT_LT(error, first_error);
  EXPECT_GT(step.observed_rmse, 0);
  EXPECT_LT(step.observed_rmse, 0.1);  // the 2D task spans about [0, 1]
  for (int k = 11; k < T - 1; ++k) ASSERT_TRUE((*planner)->Observe(Row(truth, k)).ok());
  EXPECT_TRUE((*planner)->open());
  EXPECT_LT((*planner)->last().result.goal_error, 0.01);
  ASSERT_TRUE((*planner)->Observe(Row(truth, T - 1)).ok());
  EXPECT_FALSE((*planner)->open());
  auto after = (*planner)->Observe(Row(truth, T - 1));
  EXPECT_EQ(after.status().code(), absl::StatusCode::kFailedPrecondition) << after.status();
}

TEST(OnlinePlannerTest, BadObservationsAreNamedAndChangeNothing) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 0);
  auto planner = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), Quick(model), {});
  ASSERT_TRUE(planner.ok());
  VecX<double> nan = Row(truth, 1);
  nan[1] = std::nan("");
  auto s = (*planner)->Observe(nan);
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("observation[1] = nan is not finite"), std::string::npos)
      << s.status();
  s = (*planner)->Observe(VecX<double>::Zero(3));
  EXPECT_NE(s.status().message().find("observation has 3 values; the model needs 2"),
            std::string::npos)
      << s.status();
  VecX<double> outside = Row(truth, 1);
  outside[0] = 1e6;
  s = (*planner)->Observe(outside);
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("observation"), std::string::npos) << s.status();
  EXPECT_EQ((*planner)->last().frame, 0);
  s = (*planner)->Observe(Row(truth, 1));
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->frame, 1);
}

TEST(OnlinePlannerTest, CancelledStepSpendsThePlanner) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 0);
  auto planner = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), Quick(model), {});
  ASSERT_TRUE(planner.ok());
  auto s = (*planner)->Observe(Row(truth, 1), [] { return true; });
  EXPECT_EQ(s.status().code(), absl::StatusCode::kCancelled);
  s = (*planner)->Observe(Row(truth, 2));
  EXPECT_EQ(s.status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(OnlinePlannerTest, OptionsAreCheckedByName) {
  const Model model = ShippedModel("branching_intermediate");
  const int T = model.spec.timesteps, D = model.spec.codec.raw_dims();
  auto message = [&](const OnlinePlanOptions& o) {
    return std::string(CheckOnlinePlanOptions(o, PlanLimits(), T, D).message());
  };
  OnlinePlanOptions o = Quick(model);
  EXPECT_TRUE(CheckOnlinePlanOptions(o, PlanLimits(), T, D).ok());
  o.step_candidates = 13;
  EXPECT_EQ(message(o), "step_candidates = 13; need 1..12 (the first plan's candidates)");
  o = Quick(model);
  o.step_iterations = 0;
  EXPECT_EQ(message(o), "step_iterations = 0; need 1..20000");
  o = Quick(model);
  o.window = T + 1;
  EXPECT_EQ(message(o), "window = 31; need 0..30 (0: every observed frame)");
  o = Quick(model);
  o.observed_weight = 0;
  EXPECT_EQ(message(o), "observed_weight = 0; need (0, 1000]");
  o.observed_weight = std::nan("");
  EXPECT_EQ(message(o), "observed_weight = nan; need (0, 1000]");
  o = Quick(model);
  o.first.hold_frames = 3;
  o.first.hold_dims = {0};
  EXPECT_NE(message(o).find("hold_frames = 3; online planning"), std::string::npos);
  o = Quick(model);
  o.first.candidates = 0;
  EXPECT_NE(message(o).find("candidates = 0"), std::string::npos);
}

// SI and FM on the arm task run the same loop; FM's observed commands are its inputs.
TEST(OnlinePlannerTest, BaselinesRunTheSameLoop) {
  auto sequences = ReadSequencesCsv(GLEAN_SOURCE_DIR "/data/arm_refspread/test.csv");
  ASSERT_TRUE(sequences.ok()) << sequences.status();
  const Trajectory& truth = (*sequences)[0];
  for (const char* name : {"arm_refspread_si", "arm_refspread_fm"}) {
    const Model model = ShippedModel(name);
    OnlinePlanOptions o;
    o.first = DefaultPlanOptions(model);
    o.first.iterations = 20;
    o.first.candidates = 4;
    o.step_iterations = 3;
    auto planner = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
    ASSERT_TRUE(planner.ok()) << name << ": " << planner.status();
    for (int k = 1; k <= 5; ++k) {
      auto s = (*planner)->Observe(Row(truth, k));
      ASSERT_TRUE(s.ok()) << name << ": " << s.status();
      EXPECT_TRUE(s->result.plan.allFinite()) << name;
      EXPECT_GT(s->observed_rmse, 0) << name;
    }
    if (model.kind == ModelKind::kFm) {
      // The plan's commands at the observed frames are the observed ones.
      for (int k = 1; k <= 5; ++k) {
        for (int d = 0; d < 8; ++d) {
          EXPECT_NEAR((*planner)->last().result.plan(k, d), truth(k, d), 0.5) << "frame " << k;
        }
      }
    }
  }
}

}  // namespace
}  // namespace glean::models
