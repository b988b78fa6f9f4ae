// The online planner's objective for GLean (online_planner.h): the targets SetPvrnnPlanTargets
// lays out for observed frames in a window, held frames and a goal with its weight schedule, and
// the A gradients of that objective against central finite differences in float64, over the
// window, the future and the steps before the window.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "models/plan_frames.h"
#include "models/pvrnn_kernel.h"
#include "models/pvrnn_planner.h"

namespace glean::models {
namespace {

constexpr int kOnlineRows = 2;
constexpr int kOnlineSteps = 7;

struct OnlineSetup {
  NetworkSpec spec;
  std::unique_ptr<ParamLayout> layout;
  std::vector<double> weights;
  PlanFrames frames;
  ShardInputs<double> inputs;

  // Frames 1..observed observed after the initial one, the last `window` of them scored;
  // frames 1..hold_frames hold dim 0 ("a") at its initial value until observed.
  OnlineSetup(int observed, int window, int hold_frames = 0) {
    spec.layers = {{5, 2, 2.0, 0.1}, {4, 1, 3.0, 0.05}, {3, 2, 5.0, 0.02}};
    spec.w_init = 0.03;
    spec.timesteps = kOnlineSteps;
    spec.codec = Codec({{"a", "", -1, 1, 0.3, 5}, {"b", "", 0, 10, 8, 5}});
    spec.goal_dims = {1};
    layout = std::make_unique<ParamLayout>(spec);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> normal(0, 0.6);
    std::uniform_real_distribution<double> unit(0, 1);
    weights.resize(layout->total());
    for (double& w : weights) w = normal(rng);
    auto frame = [&] {
      VecX<double> f(2);
      f << -0.9 + 1.8 * unit(rng), 0.5 + 9 * unit(rng);
      return f;
    };
    VecX<double> goal(1);
    goal << 7.5;
    auto encoded = EncodePlanFrames(spec, frame(), goal, hold_frames, {0});
    EXPECT_TRUE(encoded.ok()) << encoded.status();
    frames = *std::move(encoded);
    for (int k = 1; k <= observed; ++k) {
      EXPECT_TRUE(AddObservedFrame(spec, frame(), window, &frames).ok());
    }
    inputs.rows = kOnlineRows;
    for (const LayerSpec& l : spec.layers) {
      MatR<double> a(2 * l.z_units, kOnlineSteps * kOnlineRows),
          eps(l.z_units, kOnlineSteps * kOnlineRows);
      for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = normal(rng);
      for (Eigen::Index i = 0; i < eps.size(); ++i) eps.data()[i] = normal(rng);
      inputs.a.push_back(a);
      inputs.eps.push_back(eps);
    }
    SetPvrnnPlanTargets(frames, kOnlineSteps, &inputs);
  }

  double Loss() {
    FusedWeights<double> fused;
    fused.Compute(spec, *layout, weights.data());
    PvrnnKernel<double> kernel(spec, *layout, kOnlineRows);
    kernel.Forward(weights.data(), fused, inputs);
    double total = kernel.loss().reconstruction;
    for (double r : kernel.loss().complexity) total -= r;
    return total;
  }
};

TEST(OnlineTargetsTest, ScoreTheWindowAndTheGoalOnly) {
  OnlineSetup s(/*observed=*/3, /*window=*/2);
  EXPECT_EQ(s.frames.window_first, 2);
  EXPECT_EQ(s.inputs.scored_steps, (std::vector<int>{2, 3, kOnlineSteps - 1}));
  const int C = s.spec.codec.channels();
  for (int k = 0; k < kOnlineSteps; ++k) {
    const bool scored = k == 2 || k == 3 || k == kOnlineSteps - 1;
    for (int i = 0; i < kOnlineRows; ++i) {
      EXPECT_EQ(s.inputs.frame_weight[k * kOnlineRows + i], scored ? s.frames.frame_weight : 0.0)
          << "step " << k;
    }
  }
  // Observed frames on every channel, as encoded; the goal on the goal dim's channels only.
  for (int c = 0; c < C; ++c) {
    EXPECT_EQ(s.inputs.weighted_target(c, 3 * kOnlineRows + 1), s.frames.observed_enc(2, c));
    const double goal = c >= 5 ? s.frames.goal_enc(0, c) : 0.0;
    EXPECT_EQ(s.inputs.weighted_target(c, (kOnlineSteps - 1) * kOnlineRows), goal);
  }
  // observed_weight scales the observed frames once any is observed, not the goal.
  OnlineSetup heavy(3, 2);
  heavy.frames.observed_weight = 3;
  SetPvrnnPlanTargets(heavy.frames, kOnlineSteps, &heavy.inputs);
  EXPECT_DOUBLE_EQ(heavy.inputs.frame_weight[2 * kOnlineRows], 3 * heavy.frames.frame_weight);
  EXPECT_DOUBLE_EQ(heavy.inputs.frame_weight[(kOnlineSteps - 1) * kOnlineRows],
                   heavy.frames.frame_weight);
  // Every observed frame, the initial one included, with no window.
  OnlineSetup all(3, 0);
  EXPECT_EQ(all.inputs.scored_steps, (std::vector<int>{0, 1, 2, 3, kOnlineSteps - 1}));
  // Once the last frame is observed it takes the goal's place.
  OnlineSetup last(kOnlineSteps - 1, 0);
  EXPECT_EQ(last.inputs.scored_steps.back(), kOnlineSteps - 1);
  EXPECT_EQ(last.inputs.weighted_target(0, (kOnlineSteps - 1) * kOnlineRows),
            last.frames.observed_enc(kOnlineSteps - 2, 0));
}

// The goal's weight: the first plan's until a frame is observed, then goal_weight times it, or
// that times observed_weight and the observed frames scored.
TEST(OnlineTargetsTest, TheGoalWeighsAsItsScheduleSays) {
  const int goal_col = (kOnlineSteps - 1) * kOnlineRows;
  OnlineSetup first(0, 0);
  first.frames.goal_weight = 4;
  first.frames.goal_weight_schedule = GoalWeightSchedule::kPerObservedFrame;
  SetPvrnnPlanTargets(first.frames, kOnlineSteps, &first.inputs);
  EXPECT_EQ(first.inputs.frame_weight[goal_col], first.frames.frame_weight);  // as offline

  OnlineSetup constant(3, 2);
  constant.frames.observed_weight = 3;
  constant.frames.goal_weight = 4;
  SetPvrnnPlanTargets(constant.frames, kOnlineSteps, &constant.inputs);
  EXPECT_DOUBLE_EQ(constant.inputs.frame_weight[goal_col], 4 * constant.frames.frame_weight);
  EXPECT_DOUBLE_EQ(constant.inputs.frame_weight[goal_col + 1], 4 * constant.frames.frame_weight);
  EXPECT_DOUBLE_EQ(constant.inputs.frame_weight[2 * kOnlineRows], 3 * constant.frames.frame_weight);

  // Frames 2 and 3 are in the window: n = 2.
  OnlineSetup per_frame(3, 2);
  per_frame.frames.observed_weight = 3;
  per_frame.frames.goal_weight = 0.5;
  per_frame.frames.goal_weight_schedule = GoalWeightSchedule::kPerObservedFrame;
  SetPvrnnPlanTargets(per_frame.frames, kOnlineSteps, &per_frame.inputs);
  EXPECT_DOUBLE_EQ(per_frame.inputs.frame_weight[goal_col],
                   0.5 * 3 * 2 * per_frame.frames.frame_weight);
  // With no window frame 0 counts too: n = 4.
  OnlineSetup whole(3, 0);
  whole.frames.goal_weight_schedule = GoalWeightSchedule::kPerObservedFrame;
  whole.frames.observed_weight = 10;
  SetPvrnnPlanTargets(whole.frames, kOnlineSteps, &whole.inputs);
  EXPECT_DOUBLE_EQ(whole.inputs.frame_weight[goal_col], 10 * 4 * whole.frames.frame_weight);
}

// Frames 1..hold_frames not yet observed score the held dim at frame 0's value with the first
// plan's weight; the observed ones are scored as observed, on every channel, with theirs.
TEST(OnlineTargetsTest, ObservedFramesTakeOverHeldOnes) {
  OnlineSetup s(/*observed=*/2, /*window=*/0, /*hold_frames=*/4);
  s.frames.observed_weight = 10;
  SetPvrnnPlanTargets(s.frames, kOnlineSteps, &s.inputs);
  EXPECT_EQ(s.inputs.scored_steps, (std::vector<int>{0, 1, 2, 3, 4, kOnlineSteps - 1}));
  const int C = s.spec.codec.channels();
  for (int k = 1; k <= 4; ++k) {
    const bool observed = k <= 2;
    EXPECT_DOUBLE_EQ(s.inputs.frame_weight[k * kOnlineRows],
                     observed ? 10 * s.frames.frame_weight : s.frames.frame_weight)
        << "frame " << k;
    for (int c = 0; c < C; ++c) {
      // Dim "a" is channels 0..4.
      const double held = c < 5 ? s.frames.initial_enc(0, c) : 0.0;
      EXPECT_EQ(s.inputs.weighted_target(c, k * kOnlineRows + 1),
                observed ? s.frames.observed_enc(k - 1, c) : held)
          << "frame " << k << " channel " << c;
    }
  }
  // Frame 0 alone: every held frame is the initial frame's, as offline.
  OnlineSetup first(0, 0, 4);
  EXPECT_EQ(first.inputs.scored_steps, (std::vector<int>{0, 1, 2, 3, 4, kOnlineSteps - 1}));
  EXPECT_EQ(first.inputs.weighted_target(0, 2 * kOnlineRows), first.frames.initial_enc(0, 0));
}

// The loss moves by exactly the change of the goal's weight times its unweighted error: the
// weight scales the goal term and nothing else.
TEST(OnlineTargetsTest, TheGoalWeightScalesTheGoalTerm) {
  OnlineSetup s(3, 0);
  s.frames.observed_weight = 2;
  SetPvrnnPlanTargets(s.frames, kOnlineSteps, &s.inputs);
  const double base = s.Loss();
  const double base_weight = s.frames.GoalFrameWeight();
  EXPECT_DOUBLE_EQ(base_weight, s.frames.frame_weight);
  // The goal's unweighted error summed over the rows: the loss with only the goal scored, at
  // weight 1, less the loss with nothing scored (the complexity alone).
  const VecX<double> weights = s.inputs.frame_weight;
  s.inputs.frame_weight.setZero();
  const double complexity_only = s.Loss();
  s.inputs.frame_weight.segment((kOnlineSteps - 1) * kOnlineRows, kOnlineRows).setOnes();
  const double goal_deviation = s.Loss() - complexity_only;
  s.inputs.frame_weight = weights;
  ASSERT_GT(goal_deviation, 0);
  for (GoalWeightSchedule schedule :
       {GoalWeightSchedule::kConstant, GoalWeightSchedule::kPerObservedFrame}) {
    s.frames.goal_weight = 3;
    s.frames.goal_weight_schedule = schedule;
    SetPvrnnPlanTargets(s.frames, kOnlineSteps, &s.inputs);
    const double weight = s.frames.GoalFrameWeight();
    EXPECT_DOUBLE_EQ(weight, schedule == GoalWeightSchedule::kConstant
                                 ? 3 * s.frames.frame_weight
                                 : 3 * 2 * 4 * s.frames.frame_weight);
    EXPECT_NEAR(s.Loss() - base, (weight - base_weight) * goal_deviation, 1e-9 * std::abs(base));
  }
}

void CheckAGradients(int observed, int window, double observed_weight = 1, double goal_weight = 1,
                     GoalWeightSchedule schedule = GoalWeightSchedule::kConstant,
                     int hold_frames = 0) {
  OnlineSetup s(observed, window, hold_frames);
  s.frames.observed_weight = observed_weight;
  s.frames.goal_weight = goal_weight;
  s.frames.goal_weight_schedule = schedule;
  SetPvrnnPlanTargets(s.frames, kOnlineSteps, &s.inputs);
  FusedWeights<double> fused;
  fused.Compute(s.spec, *s.layout, s.weights.data());
  PvrnnKernel<double> kernel(s.spec, *s.layout, kOnlineRows);
  kernel.Forward(s.weights.data(), fused, s.inputs);
  std::vector<MatR<double>> ag = s.inputs.a;
  kernel.Backward(s.weights.data(), fused, s.inputs, nullptr, &ag);
  const double h = 1e-6;
  double worst = 0;
  int nonzero_before_window = 0, nonzero_future = 0;
  for (size_t l = 0; l < s.inputs.a.size(); ++l) {
    MatR<double>& a = s.inputs.a[l];
    for (int r = 0; r < a.rows(); ++r) {
      for (int col = 0; col < a.cols(); ++col) {
        const double old = a(r, col);
        a(r, col) = old + h;
        const double plus = s.Loss();
        a(r, col) = old - h;
        const double minus = s.Loss();
        a(r, col) = old;
        const double numeric = (plus - minus) / (2 * h), analytic = ag[l](r, col);
        EXPECT_NEAR(analytic, numeric, 1e-6 + 1e-5 * std::abs(numeric))
            << "A layer " << l + 1 << " row " << r << " step " << col / kOnlineRows;
        if (std::abs(numeric) > 1e-3) {
          worst = std::max(worst, std::abs(analytic - numeric) / std::abs(numeric));
        }
        const int step = col / kOnlineRows;
        if (std::abs(analytic) > 1e-9) {
          nonzero_before_window += step < s.frames.window_first;
          nonzero_future += step > observed;
        }
      }
    }
  }
  // The goal pulls on the future's A; the steps before the window still shape the scored
  // frames (the planner freezes them, not the objective).
  EXPECT_GT(nonzero_future, 0);
  if (s.frames.window_first > 0) {
    EXPECT_GT(nonzero_before_window, 0);
  }
  std::printf(
      "observed %d, window %d, goal weight %g (%s), hold %d: max relative error %.2e "
      "(|gradient| > 1e-3)\n",
      observed, window, goal_weight,
      schedule == GoalWeightSchedule::kConstant ? "constant" : "per observed frame", hold_frames,
      worst);
}

TEST(OnlineGradientTest, WholePastMatchesFiniteDifferences) { CheckAGradients(3, 0); }

TEST(OnlineGradientTest, SlidingWindowMatchesFiniteDifferences) { CheckAGradients(4, 2); }

TEST(OnlineGradientTest, HeavyObservationsMatchFiniteDifferences) { CheckAGradients(3, 0, 10); }

TEST(OnlineGradientTest, ConstantGoalWeightMatchesFiniteDifferences) {
  CheckAGradients(3, 0, 10, 4, GoalWeightSchedule::kConstant);
}

TEST(OnlineGradientTest, PerObservedFrameGoalWeightMatchesFiniteDifferences) {
  CheckAGradients(4, 2, 3, 0.5, GoalWeightSchedule::kPerObservedFrame);
}

TEST(OnlineGradientTest, HeldFramesMatchFiniteDifferences) {
  CheckAGradients(2, 0, 10, 2, GoalWeightSchedule::kPerObservedFrame, /*hold_frames=*/4);
}

}  // namespace
}  // namespace glean::models
