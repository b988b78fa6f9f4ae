// Warm starts and the stop rule: the nearest trained sequences of a hand-made model against an
// independent reconstruction (the step-by-step generator, in double), SI's the same way, FM
// refused, warm-started plans starting where their sequence left off, and plans that stop early
// giving what a plan of that many iterations gives.
#include "models/warm_start.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "absl/strings/match.h"
#include "gtest/gtest.h"
#include "models/autoregressive_planner.h"
#include "models/autoregressive_test_data.h"
#include "models/generator.h"
#include "models/plan.h"
#include "models/plan_options_request.h"
#include "models/pvrnn_kernel.h"
#include "models/pvrnn_planner.h"

namespace glean::models {
namespace {

// More than the 32 sequences NearestTrained reconstructs per pass, and not a multiple of them.
constexpr int kHandMadeSequences = 37;

// A GLean model made by hand: two layers, T = 8, two dims on [0, 1] (the goal gives dim 1), seeded
// random weights, and each sequence's A pushed its own way (sequence n's mu around
// 0.15 (n - 18)), so that their reconstructions differ.
Model HandMadeModel() {
  Model m;
  m.name = "hand_made";
  m.spec.layers = {{6, 2, 2.0, 0.1}, {4, 1, 4.0, 0.05}};
  m.spec.w_init = 0.03;
  m.spec.timesteps = 8;
  m.spec.codec = Codec({{"x", "", 0, 1, 0.05, 5}, {"y", "", 0, 1, 0.05, 5}});
  m.spec.goal_dims = {1};
  const ParamLayout layout(m.spec);
  std::mt19937_64 rng(3);
  std::normal_distribution<float> normal(0, 0.5f);
  m.weights.resize(layout.total());
  for (float& w : m.weights) w = normal(rng);
  m.sequences = kHandMadeSequences;
  const int T = m.spec.timesteps, N = m.sequences;
  for (const LayerSpec& l : m.spec.layers) {
    MatR<float> a(T * N, 2 * l.z_units);
    for (int k = 0; k < T; ++k) {
      for (int n = 0; n < N; ++n) {
        for (int u = 0; u < l.z_units; ++u) {
          // A small sigma (pre-activation -4), so that a noise draw stays near the mean.
          a(k * N + n, u) = -4.0f + 0.1f * normal(rng);
          a(k * N + n, l.z_units + u) = 0.15f * static_cast<float>(n - 18) + normal(rng);
        }
      }
    }
    m.a.push_back(a);
  }
  return m;
}

// Every trained sequence's reconstruction at the posterior mean, by the generator (double).
std::vector<Trajectory> Reconstructions(const Model& m) {
  const int T = m.spec.timesteps, N = m.sequences;
  std::vector<MatR<double>> a, eps;
  for (size_t l = 0; l < m.a.size(); ++l) {
    a.push_back(m.a[l].cast<double>());
    eps.push_back(MatR<double>::Zero(T * N, m.spec.layers[l].z_units));
  }
  return GenerateWithNoise(m.spec, m.weights, a, eps, eps, T).trajectories;
}

PlanFrames FramesOf(const Model& m, const VecX<double>& initial, const VecX<double>& goal) {
  absl::StatusOr<PlanFrames> frames = EncodePlanFrames(m.spec, initial, goal, 0, {});
  EXPECT_TRUE(frames.ok()) << frames.status();
  return *frames;
}

TEST(WarmStartTest, TheNearestTrainedSequencesAreThoseWhoseReconstructionsStartAndEndNearest) {
  const Model m = HandMadeModel();
  const std::vector<Trajectory> recon = Reconstructions(m);
  const int T = m.spec.timesteps;
  // A request between sequence 3's start and sequence 1's goal.
  VecX<double> initial = recon[3].row(0).transpose(), goal(1);
  goal << recon[1](T - 1, 1);
  const PlanOptions options;
  const PlanFrames frames = FramesOf(m, initial, goal);
  const std::unique_ptr<PlanFamily> family = MakePvrnnFamily(m, frames, options);
  ASSERT_EQ(family->trained_sequences(), kHandMadeSequences);
  const TrainedNeighbours nearest = NearestTrained(*family, frames);

  ASSERT_EQ(nearest.sequences.size(), static_cast<size_t>(kHandMadeSequences));
  for (int i = 0; i < kHandMadeSequences; ++i) {
    const int n = nearest.sequences[i];
    const double expected = (recon[n].row(0).transpose() - initial).squaredNorm() +
                            std::pow(recon[n](T - 1, 1) - goal[0], 2);
    EXPECT_NEAR(nearest.distances[i], expected, 1e-5) << "sequence " << n;
    if (i > 0) {
      EXPECT_LE(nearest.distances[i - 1], nearest.distances[i]);
    }
  }
  std::vector<bool> seen(kHandMadeSequences, false);
  for (int n : nearest.sequences) seen[n] = true;
  EXPECT_EQ(std::count(seen.begin(), seen.end(), true), kHandMadeSequences);

  // A request at one sequence's own start and goal finds that sequence first, at distance ~0,
  // in the first pass, the second and the last, partial one.
  for (int n : {0, 20, 33, kHandMadeSequences - 1}) {
    VecX<double> own_goal(1);
    own_goal << recon[n](T - 1, 1);
    const PlanFrames own = FramesOf(m, recon[n].row(0).transpose(), own_goal);
    const std::unique_ptr<PlanFamily> f = MakePvrnnFamily(m, own, options);
    const TrainedNeighbours first = NearestTrained(*f, own);
    EXPECT_EQ(first.sequences[0], n);
    EXPECT_LT(first.distances[0], 1e-8);
  }
}

// SI's trained initial latents reconstruct its training data: a request with training sequence
// n's first frame and goal finds sequence n among the nearest (A read in the wrong layout would
// not).
TEST(WarmStartTest, SiStartsFromItsTrainedInitialLatents) {
  constexpr int kSequences = 6;
  absl::StatusOr<Model> m = SmallTrainedModel(ModelKind::kSi, kSequences);
  ASSERT_TRUE(m.ok()) << m.status();
  const std::vector<Trajectory> data = SmallAutoregressiveData(m->spec, kSequences);
  const int T = m->spec.timesteps;
  const PlanOptions options;
  for (int n = 0; n < kSequences; ++n) {
    VecX<double> goal(2);
    goal << data[n](T - 1, 1), data[n](T - 1, 2);
    const PlanFrames frames = FramesOf(*m, data[n].row(0).transpose(), goal);
    absl::StatusOr<std::unique_ptr<PlanFamily>> family =
        MakeAutoregressiveFamily(*m, frames, options);
    ASSERT_TRUE(family.ok()) << family.status();
    ASSERT_EQ((*family)->trained_sequences(), kSequences);
    const TrainedNeighbours nearest = NearestTrained(**family, frames);
    ASSERT_EQ(nearest.sequences.size(), static_cast<size_t>(kSequences));
    // The small SI reconstructs its data only roughly (300 epochs): n or its neighbour first,
    // n among the first two.
    EXPECT_LE(std::abs(nearest.sequences[0] - n), 1) << "request of sequence " << n;
    EXPECT_TRUE(nearest.sequences[0] == n || nearest.sequences[1] == n) << "sequence " << n;
    for (size_t i = 1; i < nearest.distances.size(); ++i) {
      EXPECT_LE(nearest.distances[i - 1], nearest.distances[i]);
    }
  }
}

TEST(WarmStartTest, AnFmModelIsRefusedNamingWarmStart) {
  absl::StatusOr<Model> m = SmallTrainedModel(ModelKind::kFm, 4);
  ASSERT_TRUE(m.ok()) << m.status();
  VecX<double> initial(3), goal(2);
  initial << 0.2, 0.2, 0.1;
  goal << 0.5, 0.5;
  PlanOptions options;
  options.iterations = 5;
  options.candidates = 4;
  options.warm_start = true;
  absl::StatusOr<PlanResult> plan = Plan(*m, initial, goal, options);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StartsWith(plan.status().message(), "warm_start:")) << plan.status();
  // A request is refused before it is planned, in the wire's words.
  m->name = "small_fm";
  PlanOptionsRequest request;
  request.warm_start = true;
  absl::StatusOr<PlanOptions> resolved = ResolvePlanOptions(*m, request, PlanLimits());
  EXPECT_EQ(resolved.status().message(),
            "options.warm_start = true; the fm model 'small_fm' holds no trained plan variables "
            "to start from");
  EXPECT_TRUE(ResolvePlanOptions(HandMadeModel(), request, PlanLimits()).ok());
}

TEST(WarmStartTest, AWarmPlanStartsFromItsSequenceAndBeatsAColdOneOfTheSameIterations) {
  const Model m = HandMadeModel();
  const std::vector<Trajectory> recon = Reconstructions(m);
  const int T = m.spec.timesteps;
  VecX<double> goal(1);
  goal << recon[4](T - 1, 1);
  const VecX<double> initial = recon[4].row(0).transpose();
  PlanOptions options;
  options.iterations = 3;
  options.rate = 0.01;
  options.candidates = 2;
  options.batch_shards = 1;
  options.threads = 1;
  options.warm_start = true;
  absl::StatusOr<PlanResult> warm = Plan(m, initial, goal, options);
  ASSERT_TRUE(warm.ok()) << warm.status();
  options.warm_start = false;
  absl::StatusOr<PlanResult> cold = Plan(m, initial, goal, options);
  ASSERT_TRUE(cold.ok()) << cold.status();
  EXPECT_LT(warm->goal_deviation, cold->goal_deviation);
  // Three small steps from sequence 4's A: its plan is still near sequence 4's reconstruction.
  EXPECT_LT((warm->plan - recon[4]).cwiseAbs().maxCoeff(), 0.1);
}

TEST(WarmStartTest, APlanStoppedByTheRuleIsThePlanOfThatManyIterations) {
  const Model m = HandMadeModel();
  VecX<double> initial(2), goal(1);
  initial << 0.3, 0.6;
  goal << 0.8;
  PlanOptions options;
  options.iterations = 400;
  options.rate = 0.05;
  options.candidates = 4;
  options.stop_window = 20;
  options.stop_tolerance = 0.01;
  absl::StatusOr<PlanResult> stopped = Plan(m, initial, goal, options);
  ASSERT_TRUE(stopped.ok()) << stopped.status();
  EXPECT_EQ(stopped->stop_reason, StopReason::kConverged);
  ASSERT_LT(stopped->iterations, options.iterations);
  EXPECT_GT(stopped->iterations, options.stop_window);

  PlanOptions fixed = options;
  fixed.iterations = stopped->iterations;
  fixed.stop_window = 0;
  absl::StatusOr<PlanResult> same = Plan(m, initial, goal, fixed);
  ASSERT_TRUE(same.ok()) << same.status();
  EXPECT_EQ(same->stop_reason, StopReason::kIterations);
  EXPECT_EQ(same->iterations, stopped->iterations);
  EXPECT_EQ(same->plan, stopped->plan);
  EXPECT_EQ(same->loss, stopped->loss);

  // Tolerance 0 never stops: the lowest loss seen cannot rise.
  options.stop_tolerance = 0;
  options.iterations = 60;
  absl::StatusOr<PlanResult> all = Plan(m, initial, goal, options);
  ASSERT_TRUE(all.ok()) << all.status();
  EXPECT_EQ(all->iterations, 60);
  EXPECT_EQ(all->stop_reason, StopReason::kIterations);
}

TEST(WarmStartTest, TheStopOptionsAreCheckedByName) {
  PlanOptions o;
  o.iterations = 100;
  o.stop_window = 101;
  absl::Status s = CheckPlanOptions(o, PlanLimits(), 10, 2);
  EXPECT_EQ(s.message(), "stop_window = 101; need 0..100 (the iterations; 0: no early stop)");
  o.stop_window = 10;
  o.stop_tolerance = std::nan("");
  s = CheckPlanOptions(o, PlanLimits(), 10, 2);
  EXPECT_EQ(s.message(), "stop_tolerance = nan; need [0, 1)");
  o.stop_tolerance = 1;
  EXPECT_FALSE(CheckPlanOptions(o, PlanLimits(), 10, 2).ok());
  o.stop_tolerance = 0;
  EXPECT_TRUE(CheckPlanOptions(o, PlanLimits(), 10, 2).ok());
}

}  // namespace
}  // namespace glean::models
