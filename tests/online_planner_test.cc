// The online planner (models/online_planner.h) on the shipped networks: its first step is the
// offline plan (held frames and the later steps' options included), it is deterministic, it
// follows what it observes, its commands are the mean of its last plans when asked, the
// posterior-mean decoding, it refuses bad observations and options by name, and the baselines
// run the same loop.
#include "models/online_planner.h"

#include <algorithm>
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
  o.command_smoothing = 1;  // each step's commands are its plan's rows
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

// The later steps' options leave the first step alone, and held frames make it the offline plan
// with the same held frames.
TEST(OnlinePlannerTest, FirstStepIsTheOfflinePlanWhateverTheStepOptions) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 3);
  const OnlinePlanOptions plain = Quick(model);
  auto reference = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), plain, {});
  ASSERT_TRUE(reference.ok()) << reference.status();
  OnlinePlanOptions o = Quick(model);
  o.goal_weight = 7;
  o.goal_weight_schedule = GoalWeightSchedule::kPerObservedFrame;
  o.command_smoothing = 3;
  o.decode_posterior_mean = true;
  auto online = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
  ASSERT_TRUE(online.ok()) << online.status();
  EXPECT_EQ((*online)->last().result.plan, (*reference)->last().result.plan);
  EXPECT_EQ((*online)->last().result.loss, (*reference)->last().result.loss);
  EXPECT_EQ((*online)->last().commands,
            (*reference)->last().result.plan.bottomRows(model.spec.timesteps - 1));

  o = Quick(model);
  o.first.hold_frames = 6;
  o.first.hold_dims = {0, 1};
  auto held = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
  ASSERT_TRUE(held.ok()) << held.status();
  auto offline = Plan(model, Row(truth, 0), GoalOf(model, truth), o.first);
  ASSERT_TRUE(offline.ok()) << offline.status();
  EXPECT_EQ((*held)->last().result.plan, offline->plan);
  EXPECT_EQ((*held)->last().result.loss, offline->loss);
  EXPECT_NE(offline->plan, (*reference)->last().result.plan);  // the held frames count
}

// Held frames that have been observed are scored as observed: the plan reconstructs where the
// robot went, not where frame 0 was; the frames not yet observed stay held.
TEST(OnlinePlannerTest, ObservedFramesTakeOverHeldOnes) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 0);
  OnlinePlanOptions o = Quick(model);
  o.first.hold_frames = 12;
  o.first.hold_dims = {0, 1};
  o.step_iterations = 30;
  auto planner = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
  ASSERT_TRUE(planner.ok()) << planner.status();
  const int observed = 8;
  for (int k = 1; k <= observed; ++k) ASSERT_TRUE((*planner)->Observe(Row(truth, k)).ok());
  const Trajectory& plan = (*planner)->last().result.plan;
  // The demonstration has left frame 0 by then.
  ASSERT_GT((truth.row(observed) - truth.row(0)).norm(), 0.1);
  EXPECT_LT((plan.row(observed) - truth.row(observed)).norm(),
            (plan.row(observed) - truth.row(0)).norm());
  EXPECT_LT((*planner)->last().observed_rmse, 0.1);
  for (int k = observed + 1; k < model.spec.timesteps; ++k) {
    auto step = (*planner)->Observe(Row(truth, k));
    ASSERT_TRUE(step.ok()) << step.status();
  }
  EXPECT_FALSE((*planner)->open());
}

// command_smoothing n: the commands of step t are the mean of the plans of steps t, t-1, ..,
// t-n+1 over frames t+1..; the plans are the ones without smoothing (it changes only what is
// sent), and 1 sends the plan's own rows.
TEST(OnlinePlannerTest, SmoothedCommandsAreTheMeanOfTheLastPlans) {
  const Model model = ShippedModel("branching_intermediate");
  const int T = model.spec.timesteps;
  const Trajectory truth = TestSequence(model, 10);
  OnlinePlanOptions o = Quick(model);
  auto plain = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
  o.command_smoothing = 3;
  auto smooth = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
  ASSERT_TRUE(plain.ok() && smooth.ok());
  std::vector<Trajectory> plans = {(*smooth)->last().result.plan};
  EXPECT_EQ((*smooth)->last().commands, plans[0].bottomRows(T - 1));
  for (int t = 1; t < T; ++t) {
    auto a = (*plain)->Observe(Row(truth, t));
    auto b = (*smooth)->Observe(Row(truth, t));
    ASSERT_TRUE(a.ok() && b.ok()) << a.status() << b.status();
    EXPECT_EQ(a->result.plan, b->result.plan) << "frame " << t;
    EXPECT_EQ(a->commands, a->result.plan.bottomRows(T - 1 - t)) << "frame " << t;
    plans.push_back(b->result.plan);
    const int n = std::min(t + 1, 3);
    ASSERT_EQ(b->commands.rows(), T - 1 - t);
    ASSERT_EQ(b->commands.cols(), model.spec.codec.raw_dims());
    for (int k = t + 1; k < T; ++k) {
      for (int d = 0; d < b->commands.cols(); ++d) {
        double mean = 0;
        for (int s = t - n + 1; s <= t; ++s) mean += plans[s](k, d);
        mean /= n;
        EXPECT_NEAR(b->commands(k - t - 1, d), mean, 1e-12) << "frame " << t << " row " << k;
      }
    }
    if (t < T - 1) {
      EXPECT_NE(b->commands, a->commands) << "frame " << t;
    }
  }
  EXPECT_EQ((*smooth)->last().commands.rows(), 0);  // after the last frame
}

// decode_posterior_mean: the same seed gives the same plans; they differ from the sampled
// decoding's, while the optimisation, the candidate and its scored loss stay the same.
TEST(OnlinePlannerTest, PosteriorMeanDecodingIsDeterministicAndDiffers) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 10);
  OnlinePlanOptions o = Quick(model);
  auto sampled = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
  o.decode_posterior_mean = true;
  auto a = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
  auto b = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), o, {});
  ASSERT_TRUE(sampled.ok() && a.ok() && b.ok());
  EXPECT_EQ((*a)->last().result.plan, (*sampled)->last().result.plan);  // the first step
  for (int t = 1; t < 8; ++t) {
    auto ss = (*sampled)->Observe(Row(truth, t));
    auto sa = (*a)->Observe(Row(truth, t));
    auto sb = (*b)->Observe(Row(truth, t));
    ASSERT_TRUE(ss.ok() && sa.ok() && sb.ok());
    EXPECT_EQ(sa->result.plan, sb->result.plan) << "frame " << t;
    EXPECT_EQ(sa->commands, sb->commands) << "frame " << t;
    EXPECT_NE(sa->result.plan, ss->result.plan) << "frame " << t;
    EXPECT_EQ(sa->commands, sa->result.plan.bottomRows(sa->commands.rows()));
    EXPECT_EQ(sa->result.loss, ss->result.loss) << "frame " << t;
    EXPECT_EQ(sa->result.best_candidate, ss->result.best_candidate) << "frame " << t;
    EXPECT_TRUE(sa->result.plan.allFinite());
  }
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

// A first plan on two threads and steps on one, or the other way round, give the session of one
// thread throughout: the threads split work, never the numbers. Warm-started, too.
TEST(OnlinePlannerTest, ThePlansDoNotDependOnTheFirstPlansOrTheStepsThreads) {
  const Model model = ShippedModel("branching_intermediate");
  const Trajectory truth = TestSequence(model, 10);
  for (const bool warm : {false, true}) {
    OnlinePlanOptions one = Quick(model);
    one.first.warm_start = warm;
    one.first.threads = 1;
    one.step_threads = 1;
    OnlinePlanOptions first_on_two = one;
    first_on_two.first.threads = 2;
    OnlinePlanOptions steps_on_two = one;
    steps_on_two.step_threads = 2;
    auto a = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), one, {});
    auto b = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), first_on_two, {});
    auto c = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), steps_on_two, {});
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    EXPECT_EQ((*a)->last().result.plan, (*b)->last().result.plan) << "warm " << warm;
    for (int k = 1; k < 4; ++k) {
      auto sa = (*a)->Observe(Row(truth, k));
      auto sb = (*b)->Observe(Row(truth, k));
      auto sc = (*c)->Observe(Row(truth, k));
      ASSERT_TRUE(sa.ok() && sb.ok() && sc.ok());
      EXPECT_EQ(sa->result.plan, sb->result.plan) << "warm " << warm << ", step " << k;
      EXPECT_EQ(sa->result.plan, sc->result.plan) << "warm " << warm << ", step " << k;
    }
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
  EXPECT_LT((*planner)->last().result.goal_deviation, 0.01);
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
  EXPECT_NE(s.status().message().find("observation.values[1] (y) = nan is not finite"),
            std::string::npos)
      << s.status();
  s = (*planner)->Observe(VecX<double>::Zero(3));
  EXPECT_NE(s.status().message().find("observation.values: 3 values given; the model needs 2"),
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
  o.goal_weight = 0;
  EXPECT_EQ(message(o), "goal_weight = 0; need (0, 1000]");
  o.goal_weight = 1001;
  EXPECT_EQ(message(o), "goal_weight = 1001; need (0, 1000]");
  o.goal_weight = std::nan("");
  EXPECT_EQ(message(o), "goal_weight = nan; need (0, 1000]");
  o.goal_weight = 1000;
  o.goal_weight_schedule = GoalWeightSchedule::kPerObservedFrame;
  EXPECT_TRUE(CheckOnlinePlanOptions(o, PlanLimits(), T, D).ok());
  o.goal_weight_schedule = static_cast<GoalWeightSchedule>(5);
  EXPECT_EQ(message(o), "goal_weight_schedule = 5; need constant or per observed frame");
  o = Quick(model);
  o.command_smoothing = 0;
  EXPECT_EQ(message(o), "command_smoothing = 0; need 1..10 (1: the current plan only)");
  o.command_smoothing = 11;
  EXPECT_EQ(message(o), "command_smoothing = 11; need 1..10 (1: the current plan only)");
  o.command_smoothing = 10;
  EXPECT_TRUE(CheckOnlinePlanOptions(o, PlanLimits(), T, D).ok());
  // Held frames as the offline plan checks them.
  o = Quick(model);
  o.first.hold_frames = 3;
  o.first.hold_dims = {0};
  EXPECT_TRUE(CheckOnlinePlanOptions(o, PlanLimits(), T, D).ok());
  o.first.hold_dims = {};
  EXPECT_EQ(message(o), "hold_dims is empty; hold_frames = 3 needs the dims to hold");
  o.first.hold_frames = 29;
  o.first.hold_dims = {0};
  EXPECT_EQ(message(o), "hold_frames = 29; need 0..28 (the frames between the first and the last)");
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
    // The goal weight reaches both families' targets; the posterior-mean decoding changes SI's
    // plan (its initial latent is drawn) and not FM's (it draws nothing); held frames run.
    OnlinePlanOptions other = o;
    other.goal_weight = 5;
    other.goal_weight_schedule = GoalWeightSchedule::kPerObservedFrame;
    other.decode_posterior_mean = true;
    other.command_smoothing = 2;
    other.first.hold_frames = 10;
    other.first.hold_dims = {11, 12, 13};
    auto weighted = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), other, {});
    ASSERT_TRUE(weighted.ok()) << name << ": " << weighted.status();
    other.goal_weight = 1;
    other.goal_weight_schedule = GoalWeightSchedule::kConstant;
    auto mean = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), other, {});
    other.decode_posterior_mean = false;
    auto sampled = OnlinePlanner::Start(model, Row(truth, 0), GoalOf(model, truth), other, {});
    ASSERT_TRUE(mean.ok() && sampled.ok()) << name;
    for (int k = 1; k <= 3; ++k) {
      auto w = (*weighted)->Observe(Row(truth, k));
      auto m = (*mean)->Observe(Row(truth, k));
      auto s = (*sampled)->Observe(Row(truth, k));
      ASSERT_TRUE(w.ok() && m.ok() && s.ok()) << name << ": " << w.status() << m.status();
      EXPECT_NE(w->result.loss, m->result.loss) << name << " frame " << k;
      EXPECT_EQ(m->result.loss, s->result.loss) << name << " frame " << k;
      EXPECT_TRUE(m->result.plan.allFinite()) << name;
      if (model.kind == ModelKind::kFm) {
        EXPECT_EQ(m->result.plan, s->result.plan) << name << " frame " << k;
      } else {
        EXPECT_NE(m->result.plan, s->result.plan) << name << " frame " << k;
      }
    }
  }
}

}  // namespace
}  // namespace glean::models
