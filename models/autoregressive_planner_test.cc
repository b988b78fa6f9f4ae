// Planning with FM and SI through models::Plan, on small models trained on the synthetic task.
#include "models/autoregressive_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "models/autoregressive_test_data.h"
#include "models/plan.h"

namespace glean::models {
namespace {

constexpr int kTrainedSequences = 8;

Model TrainedModel(ModelKind kind) {
  absl::StatusOr<Model> m = SmallTrainedModel(kind, kTrainedSequences);
  EXPECT_TRUE(m.ok()) << m.status();
  return *std::move(m);
}

const Model& ModelOf(ModelKind kind) {
  static const Model* fm = new Model(TrainedModel(ModelKind::kFm));
  static const Model* si = new Model(TrainedModel(ModelKind::kSi));
  return kind == ModelKind::kFm ? *fm : *si;
}

// The initial frame and the goal (dims 1 and 2 of the last frame) of a sequence away from the
// middle of the trained ones, so that neither the initial pose held (FM) nor A = 0 (SI) reaches
// it: level 0.62 for FM, 0.76 for SI. (FM's predictions of a goal as far as 0.76 are so
// confidently wrong that the reference's clipped log ratio passes no gradient.)
struct Request {
  VecX<double> initial, goal;
};
Request RequestOf(const Model& m) {
  const int index = m.kind == ModelKind::kFm ? 9 : 13;
  const Trajectory t = SmallAutoregressiveData(m.spec, 2 * kTrainedSequences - 1)[index];
  Request r;
  r.initial = t.row(0).transpose();
  r.goal = VecX<double>(2);
  r.goal << t(t.rows() - 1, 1), t(t.rows() - 1, 2);
  return r;
}

PlanOptions SmallOptions() {
  PlanOptions o;
  o.iterations = 150;
  o.rate = 0.05;
  o.candidates = 6;
  o.seed = 3;
  o.progress_interval = 10;
  return o;
}

class AutoregressivePlannerTest : public ::testing::TestWithParam<ModelKind> {};

TEST_P(AutoregressivePlannerTest, PlanningReducesThePlanLoss) {
  const Model& m = ModelOf(GetParam());
  const Request r = RequestOf(m);
  std::vector<PlanProgress> reports;
  PlanOptions options = SmallOptions();
  options.progress_interval = 1;  // the first report has the losses before any update
  auto result = Plan(m, r.initial, r.goal, options, [&](const PlanProgress& p) {
    reports.push_back(p);
    return true;
  });
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(reports.size(), 150u);
  EXPECT_EQ(reports.back().iteration, 150);
  double mean = 0;
  for (double l : result->candidate_loss) mean += l / result->candidate_loss.size();
  std::printf("%s plan: best loss %.4f -> %.4f, mean %.4f -> %.4f, goal deviation %.2e -> %.2e\n",
              ModelKindName(m.kind), reports.front().best_loss, result->loss,
              reports.front().mean_loss, mean, reports.front().goal_deviation,
              result->goal_deviation);
  // Measured: fm best 1.63 -> 0.022, mean 1.64 -> 0.21; si best 0.25 -> 0.07, mean 0.98 -> 0.09.
  EXPECT_LT(result->loss, 0.5 * reports.front().best_loss);
  EXPECT_LT(mean, 0.5 * reports.front().mean_loss);
  EXPECT_LT(result->goal_deviation, reports.front().goal_deviation);
  for (const PlanProgress& p : reports) EXPECT_LE(p.best_loss, p.mean_loss);

  // The result's fields, as GLean fills them.
  EXPECT_EQ(result->plan.rows(), m.spec.timesteps);
  EXPECT_EQ(result->plan.cols(), 3);
  EXPECT_EQ(result->iterations, 150);
  EXPECT_EQ(result->candidate_loss.size(), 6u);
  EXPECT_EQ(result->candidate_loss[result->best_candidate], result->loss);
  ASSERT_EQ(result->complexity.size(), 3u);
  ASSERT_EQ(result->kld_per_step.rows(), m.spec.timesteps);
  double complexity = 0;
  for (double c : result->complexity) complexity += c;
  EXPECT_NEAR(result->reconstruction + complexity, result->loss, 1e-9);
  const double goal_deviation =
      std::pow(result->plan(11, 1) - r.goal[0], 2) + std::pow(result->plan(11, 2) - r.goal[1], 2);
  EXPECT_DOUBLE_EQ(result->goal_deviation, goal_deviation);
  if (GetParam() == ModelKind::kFm) {
    // FM has no z: no KL terms; its plan starts at the given initial frame exactly.
    EXPECT_EQ(result->kld_sum, 0);
    EXPECT_EQ(result->kld_mean, 0);
    EXPECT_EQ(complexity, 0);
    EXPECT_TRUE(result->kld_per_step.isZero());
    for (const PlanProgress& p : reports) EXPECT_EQ(p.kld, 0);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(result->plan(0, j), r.initial[j]);
  } else {
    // SI: KL only at the first step.
    EXPECT_GT(result->kld_sum, 0);
    EXPECT_DOUBLE_EQ(result->kld_mean, result->kld_sum / m.spec.timesteps);
    EXPECT_TRUE(result->kld_per_step.bottomRows(m.spec.timesteps - 1).isZero());
    EXPECT_GT(complexity, 0);
  }
}

TEST_P(AutoregressivePlannerTest, SameSeedSamePlanWhateverTheThreadsOrProgress) {
  const Model& m = ModelOf(GetParam());
  const Request r = RequestOf(m);
  PlanOptions a = SmallOptions(), b = a, c = a;
  a.threads = 1;
  b.threads = 2;
  b.progress_plan = true;
  b.all_candidates = true;
  c.seed = 4;
  auto pa = Plan(m, r.initial, r.goal, a);
  std::vector<Trajectory> progress_plans;
  auto pb = Plan(m, r.initial, r.goal, b, [&](const PlanProgress& p) {
    progress_plans.push_back(p.best_plan);
    return true;
  });
  auto pc = Plan(m, r.initial, r.goal, c);
  ASSERT_TRUE(pa.ok() && pb.ok() && pc.ok());
  EXPECT_EQ(pa->plan, pb->plan);
  EXPECT_EQ(pa->candidate_loss, pb->candidate_loss);
  EXPECT_NE(pa->plan, pc->plan);
  ASSERT_EQ(pb->candidates.size(), 6u);
  EXPECT_EQ(pb->candidates[pb->best_candidate], pb->plan);
  ASSERT_EQ(progress_plans.size(), 15u);
  EXPECT_EQ(progress_plans.back().rows(), m.spec.timesteps);
}

TEST_P(AutoregressivePlannerTest, CancellationEndsThePlan) {
  const Model& m = ModelOf(GetParam());
  const Request r = RequestOf(m);
  int asked = 0;
  auto cancelled = Plan(m, r.initial, r.goal, SmallOptions(), nullptr, [&] { return ++asked > 3; });
  EXPECT_EQ(cancelled.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(asked, 4);
  auto stopped = Plan(m, r.initial, r.goal, SmallOptions(),
                      [](const PlanProgress& p) { return p.iteration < 20; });
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kCancelled);
  EXPECT_NE(stopped.status().message().find("after iteration 20"), std::string::npos);
}

TEST_P(AutoregressivePlannerTest, RejectsBadRequestsNamingTheField) {
  const Model& m = ModelOf(GetParam());
  const Request r = RequestOf(m);
  VecX<double> short_goal = r.goal.head(1);
  EXPECT_NE(Plan(m, r.initial, short_goal, SmallOptions()).status().message().find("goal"),
            std::string::npos);
  Model wrong = m;
  wrong.weights.pop_back();
  auto p = Plan(wrong, r.initial, r.goal, SmallOptions());
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.status().message().find("weights"), std::string::npos) << p.status();
}

TEST_P(AutoregressivePlannerTest, HeldFramesPullTheHeldDimsToTheInitialFrame) {
  const Model& m = ModelOf(GetParam());
  const Request r = RequestOf(m);
  PlanOptions o = SmallOptions();
  auto free = Plan(m, r.initial, r.goal, o);
  o.hold_frames = 4;
  o.hold_dims = {1};
  auto held = Plan(m, r.initial, r.goal, o);
  ASSERT_TRUE(free.ok() && held.ok()) << held.status();
  auto drift = [&](const Trajectory& plan) {
    double d = 0;
    for (int k = 1; k <= 4; ++k) d = std::max(d, std::abs(plan(k, 1) - r.initial[1]));
    return d;
  };
  std::printf(
      "%s: follow's drift over frames 1-4 %.4f free, %.4f held; goal deviation %.2e, %.2e\n",
      ModelKindName(m.kind), drift(free->plan), drift(held->plan), free->goal_deviation,
      held->goal_deviation);
  // Measured: fm 0.31 -> 0.06; si 0.29 -> 0.17 (its one latent also has the goal to meet).
  EXPECT_LT(drift(held->plan), 0.75 * drift(free->plan));
}

INSTANTIATE_TEST_SUITE_P(Kinds, AutoregressivePlannerTest,
                         ::testing::Values(ModelKind::kFm, ModelKind::kSi),
                         [](const auto& info) { return std::string(ModelKindName(info.param)); });

TEST(AutoregressivePlannerTest, FmCandidatesStartFromTheHeldInitialPoseWithSeededNoise) {
  const Model& m = ModelOf(ModelKind::kFm);
  const Request r = RequestOf(m);
  PlanOptions o = SmallOptions();
  o.iterations = 1;
  o.rate = 1e-9;  // one negligible step: the plans are the initial motor sequences
  o.all_candidates = true;
  auto p = Plan(m, r.initial, r.goal, o);
  ASSERT_TRUE(p.ok()) << p.status();
  // Candidates differ (the seeded noise), but each motor sequence stays near the initial pose.
  EXPECT_NE(p->candidates[0], p->candidates[1]);
  for (const Trajectory& c : p->candidates) {
    EXPECT_EQ(c(0, 0), r.initial[0]);
    for (int k = 1; k + 1 < m.spec.timesteps; ++k) EXPECT_NEAR(c(k, 0), r.initial[0], 0.35) << k;
  }
}

TEST_P(AutoregressivePlannerTest, APlanThatIsNotFiniteIsAnError) {
  Model overflowing = ModelOf(GetParam());
  std::fill(overflowing.weights.begin(), overflowing.weights.end(), 3.4e38f);
  const Request r = RequestOf(overflowing);
  PlanOptions options = SmallOptions();
  options.iterations = 2;
  auto p = Plan(overflowing, r.initial, r.goal, options);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInternal) << p.status();
  EXPECT_NE(p.status().message().find("not finite"), std::string::npos) << p.status();
}

}  // namespace
}  // namespace glean::models
