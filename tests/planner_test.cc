#include <algorithm>
#include <cmath>

#include "base/atomic_file.h"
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

// Test sequence `index` of the arm dataset on the authors' scene spread, raw [80, 17].
Trajectory ArmTestSequence(int index) {
  auto text = ReadFile(GLEAN_SOURCE_DIR "/data/arm_refspread/test.csv");
  EXPECT_TRUE(text.ok()) << text.status();
  auto table = ParseCsv(*text);
  EXPECT_TRUE(table.ok()) << table.status();
  auto sequences = SequencesFromCsv(*table);
  EXPECT_TRUE(sequences.ok()) << sequences.status();
  return (*sequences)[index];
}

// The largest |plan - initial| over frames 1..frames of `dims`.
double DriftFromInitial(const Trajectory& plan, const VecX<double>& initial,
                        const std::vector<int>& dims, int frames) {
  double drift = 0;
  for (int k = 1; k <= frames; ++k) {
    for (int d : dims) drift = std::max(drift, std::abs(plan(k, d) - initial[d]));
  }
  return drift;
}

PlanOptions Quick(const Model& model) {
  PlanOptions o = DefaultPlanOptions(model);
  o.iterations = 200;
  return o;
}

TEST(PlannerTest, ReachesTheGoalsOfLeftAndRightTestSequences) {
  const Model model = ShippedModel("branching_intermediate");
  for (int index : {0, 10}) {
    const Trajectory truth = TestSequence(model, index);
    const VecX<double> init = truth.row(0).transpose(), goal = truth.row(29).transpose();
    auto plan = Plan(model, init, goal, DefaultPlanOptions(model));
    ASSERT_TRUE(plan.ok()) << plan.status();
    ASSERT_EQ(plan->plan.rows(), 30);
    // Measured with seed 0: goal deviations 5.5e-5 and 3.6e-5, RMSE 0.015 and 0.080 (test 10's
    // plan takes the right branch along a path of its own).
    EXPECT_LT(plan->goal_deviation, 1e-3) << "test " << index;
    const double rmse = std::sqrt((plan->plan - truth).array().square().mean());
    EXPECT_LT(rmse, 0.1) << "test " << index;
    EXPECT_NEAR(plan->plan(0, 0), truth(0, 0), 0.03);
    EXPECT_GT(plan->kld_sum, 0);
    EXPECT_NEAR(plan->kld_mean * 30, plan->kld_sum, 1e-9);
  }
}

TEST(PlannerTest, SameSeedSamePlanAnotherSeedAnother) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 1);
  const VecX<double> init = truth.row(0).transpose(), goal = truth.row(29).transpose();
  PlanOptions a = Quick(model), b = Quick(model), c = Quick(model);
  a.threads = 1;
  b.threads = 2;
  c.seed = 1;
  auto pa = Plan(model, init, goal, a), pb = Plan(model, init, goal, b),
       pc = Plan(model, init, goal, c);
  ASSERT_TRUE(pa.ok() && pb.ok() && pc.ok());
  EXPECT_EQ(pa->plan, pb->plan) << "thread count must not matter";
  EXPECT_EQ(pa->candidate_loss, pb->candidate_loss);
  EXPECT_NE(pa->plan, pc->plan);
}

TEST(PlannerTest, ProgressIsReportedAndCanStopThePlan) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 2);
  PlanOptions o = Quick(model);
  o.progress_interval = 25;
  std::vector<PlanProgress> seen;
  auto plan = Plan(model, truth.row(0).transpose(), truth.row(29).transpose(), o,
                   [&](const PlanProgress& p) {
                     seen.push_back(p);
                     return true;
                   });
  ASSERT_TRUE(plan.ok());
  ASSERT_EQ(seen.size(), 8u);
  EXPECT_EQ(seen.back().iteration, 200);
  EXPECT_LT(seen.back().best_loss, seen.front().best_loss) << "optimisation lowers the loss";
  for (const PlanProgress& p : seen) EXPECT_LE(p.best_loss, p.mean_loss);

  int calls = 0;
  auto stopped = Plan(model, truth.row(0).transpose(), truth.row(29).transpose(), o,
                      [&](const PlanProgress&) { return ++calls < 3; });
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(calls, 3);
  EXPECT_NE(stopped.status().message().find("iteration 75"), std::string::npos) << stopped.status();
}

TEST(PlannerTest, ACancellationCheckStopsBetweenIterations) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 2);
  PlanOptions o = Quick(model);
  o.progress_interval = 1000;  // no progress report before the end
  int asked = 0;
  auto stopped = Plan(model, truth.row(0).transpose(), truth.row(29).transpose(), o, nullptr,
                      [&] { return ++asked > 7; });
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(asked, 8);
  EXPECT_NE(stopped.status().message().find("before iteration 8"), std::string::npos)
      << stopped.status();
}

TEST(PlannerTest, AllCandidatesOnRequest) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 3);
  PlanOptions o = Quick(model);
  o.iterations = 20;
  o.candidates = 7;
  o.all_candidates = true;
  auto plan = Plan(model, truth.row(0).transpose(), truth.row(29).transpose(), o);
  ASSERT_TRUE(plan.ok());
  ASSERT_EQ(plan->candidates.size(), 7u);
  ASSERT_EQ(plan->candidate_loss.size(), 7u);
  EXPECT_EQ(plan->candidates[plan->best_candidate], plan->plan);
  for (double l : plan->candidate_loss) EXPECT_GE(l, plan->loss);
}

TEST(PlannerTest, HeldFramesKeepTheSceneWhereTheInitialFrameShowsIt) {
  const Model model = ShippedModel("arm_refspread_intermediate_init20");
  // Test 0: without holding, this model's plan moves the task block 4.7 cm in y before the
  // grasp (frame 20), so the gripper closes beside it.
  const Trajectory truth = ArmTestSequence(0);
  const VecX<double> init = truth.row(0).transpose();
  VecX<double> goal(9);
  for (int g = 0; g < 9; ++g) goal[g] = truth(79, 8 + g);
  PlanOptions o = DefaultPlanOptions(model);
  o.iterations = 300;
  o.candidates = 24;
  const std::vector<int> blocks = {11, 12, 13, 14, 15, 16};
  auto free = Plan(model, init, goal, o);
  o.hold_dims = blocks;
  auto unheld = Plan(model, init, goal, o);  // hold_dims alone change nothing
  o.hold_frames = 17;
  auto held = Plan(model, init, goal, o);
  ASSERT_TRUE(free.ok() && unheld.ok() && held.ok()) << held.status();
  EXPECT_EQ(free->plan, unheld->plan);
  EXPECT_EQ(free->candidate_loss, unheld->candidate_loss);
  const double drift_free = DriftFromInitial(free->plan, init, blocks, 17);
  const double drift_held = DriftFromInitial(held->plan, init, blocks, 17);
  // Measured: 4.2 cm without holding, 1.4 cm held; goal deviations 2.8 and 2.2 cm^2.
  EXPECT_LT(drift_held, 0.5 * drift_free) << drift_free << " cm without holding";
  EXPECT_LT(held->goal_deviation, 2 * free->goal_deviation) << "the goal still binds";
}

TEST(PlannerTest, RejectsBadRequestsNamingTheField) {
  const Model model = ShippedModel("branching_intermediate");
  const VecX<double> ok = VecX<double>::Constant(2, 0.2);
  auto expect = [&](const VecX<double>& init, const VecX<double>& goal, PlanOptions o,
                    const std::string& needle) {
    auto p = Plan(model, init, goal, o);
    ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << needle;
    EXPECT_NE(p.status().message().find(needle), std::string::npos) << p.status();
  };
  PlanOptions o = Quick(model);
  // The words glean-server answers a PlanRequest with (models::CheckRawFrame).
  expect(VecX<double>::Constant(3, 0.2), ok, o, "initial: 3 values given; the model needs 2");
  expect(ok, VecX<double>::Constant(1, 0.2), o, "goal: 1 values given; the model needs 2");
  VecX<double> nan = ok;
  nan[1] = std::nan("");
  expect(nan, ok, o, "initial[1] (y) = nan is not finite");
  expect(ok, VecX<double>::Constant(2, 1.5), o,
         "goal[0] (x) = 1.5 is outside the codec range [0, 1]");
  PlanOptions bad = o;
  bad.iterations = 0;
  expect(ok, ok, bad, "iterations = 0");
  bad = o;
  bad.candidates = 100000;
  expect(ok, ok, bad, "candidates = 100000");
  bad = o;
  bad.rate = -1;
  expect(ok, ok, bad, "rate = -1");
  bad = o;
  bad.hold_frames = 29;  // T = 30: frames 1..28 lie between the first and the last
  bad.hold_dims = {0};
  expect(ok, ok, bad, "hold_frames = 29; need 0..28");
  bad.hold_frames = -1;
  expect(ok, ok, bad, "hold_frames = -1");
  bad.hold_frames = 5;
  bad.hold_dims = {};
  expect(ok, ok, bad, "hold_dims is empty; hold_frames = 5");
  bad.hold_dims = {1, 2};
  expect(ok, ok, bad, "hold_dims[1] = 2; need 0..1");
  bad.hold_dims = {1, 1};
  expect(ok, ok, bad, "hold_dims[1] = 1 is given twice");
}

TEST(PlannerTest, TheCallersLimitsBoundTheOptions) {
  const Model model = ShippedModel("branching_intermediate");
  const VecX<double> ok = VecX<double>::Constant(2, 0.2);
  PlanLimits limits;
  limits.max_iterations = 20;
  limits.max_candidates = 8;
  limits.max_rate = 0.1;
  PlanOptions o = Quick(model);
  o.iterations = 21;
  o.candidates = 8;
  auto p = Plan(model, ok, ok, o, limits);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.status().message().find("iterations = 21; need 1..20"), std::string::npos)
      << p.status();
  o.iterations = 20;
  o.candidates = 9;
  p = Plan(model, ok, ok, o, limits);
  EXPECT_NE(p.status().message().find("candidates = 9; need 1..8"), std::string::npos)
      << p.status();
  o.candidates = 8;
  o.rate = 0.2;
  p = Plan(model, ok, ok, o, limits);
  EXPECT_NE(p.status().message().find("rate = 0.2; need (0, 0.1]"), std::string::npos)
      << p.status();
  o.rate = 0.05;
  p = Plan(model, ok, ok, o, limits);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->iterations, 20);
  EXPECT_EQ(p->candidate_loss.size(), 8u);
}

}  // namespace
}  // namespace glean::models
