// Online planning (docs/numerics.md sec. 14): recognise, replan and act while the robot moves.
// At control step t the frames 0..t have been observed. One optimisation, with every weight
// frozen, infers the plan variables so that the posterior reconstructs the observed frames
// (error regression) and the plan's last frame meets the goal (GLean's plan objective over the
// future), warm-started from step t-1's variables and Adam state, for a fixed iteration budget.
// The plan's frames t+1.. (or their mean over the last few steps' plans) are the commands to
// execute next.
//
// The first step (frame 0 only) is an offline plan of K candidates with the plan's full budget,
// made before the robot moves; every later step carries on the `step_candidates` best of them
// (by the first step's loss) with `step_iterations` iterations, which is what bounds a step's
// time. Every model family runs the same loop (plan_loop.h):
//   GLean: A of every step; the observed frames are scored on every dim, each with the initial
//     frame's weight times observed_weight, and the goal with its own weight (goal_weight and
//     its schedule); with a window of W frames only frames t-W+1..t are scored and A of the
//     steps before them is frozen at what was inferred while they were in the window. Frames
//     1..hold_frames not yet observed score the held dims at their values in frame 0.
//   SI: its initial latent's A, re-inferred from the observed frames the same way.
//   FM: the observed frames are its inputs (the motor commands and the senses as they were), and
//     it re-searches its motor plan for the steps after t.
// Same model, seed, options and observations: the same plans, bit for bit.
#ifndef GLEAN_MODELS_ONLINE_PLANNER_H_
#define GLEAN_MODELS_ONLINE_PLANNER_H_

#include <memory>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "models/eigen_types.h"
#include "models/model.h"
#include "models/plan.h"
#include "models/plan_frames.h"

namespace glean::models {

// What a session gets for the goal weighting, the command smoothing and the decoding when it
// asks for none (OnlinePlanOptions' defaults, and so glean-server's), chosen by measurement on
// the arm task (docs/experiments/arm.md, "Keeping the goal in view"): the goal keeps half the
// weight of the observed frames as they accumulate, and the commands are the newest plan's (the
// mean of the last plans lags a world that changes). goal_weight 1 and kConstant are the
// behaviour before these options.
inline constexpr double kDefaultGoalWeight = 0.5;
inline constexpr GoalWeightSchedule kDefaultGoalWeightSchedule =
    GoalWeightSchedule::kPerObservedFrame;
inline constexpr int kDefaultCommandSmoothing = 1;
inline constexpr bool kDefaultDecodePosteriorMean = false;

struct OnlinePlanOptions {
  // The first step's plan: candidates, iterations, rate, seed, shards, threads, progress, and
  // the held frames (hold_frames, hold_dims): frames 1..hold_frames score the held dims at their
  // values in frame 0 until each is observed, from when it is scored as observed instead.
  PlanOptions first;
  // Iterations of every later step; a session gets its model's plan_defaults.step_iterations.
  int step_iterations = PlanDefaults().step_iterations;
  int step_candidates = 1;  // candidates carried on after the first step, the best ones
  // Threads of every step after the first (first.threads is the first plan's): a step of a few
  // iterations on a few candidates spends more handing shards to a second thread than it saves.
  // Steps do not depend on it.
  int step_threads = 1;
  int window = 0;  // observed frames scored: 0 every one, else the last `window`
  // Each observed frame's weight in the later steps, as a multiple of the initial frame's in
  // the plan objective (docs/numerics.md sec. 14).
  double observed_weight = 10;
  // The goal frame's weight in the later steps, as a multiple of its weight in the first plan
  // (frame_weight): kConstant, frame_weight * goal_weight; kPerObservedFrame, frame_weight *
  // goal_weight * observed_weight * n, n the observed frames scored, so that the goal keeps its
  // share against them as they accumulate. The first step's is frame_weight, as offline.
  double goal_weight = kDefaultGoalWeight;
  GoalWeightSchedule goal_weight_schedule = kDefaultGoalWeightSchedule;
  // The commands of step t (OnlineStep::commands) are the mean, frame by frame, of the plans of
  // steps t, t-1, .., t-command_smoothing+1 (those there are) over frames t+1..T-1; 1: this
  // step's plan alone.
  int command_smoothing = kDefaultCommandSmoothing;
  // Every later step's plan is decoded from one more forward pass with the posterior at its
  // mean (eps = 0) instead of the scoring pass's noise draw; the candidate is still the one of
  // lowest scored loss, and the loss terms are the scored pass's. FM draws no noise: no change.
  bool decode_posterior_mean = kDefaultDecodePosteriorMean;
};

// The options against the limits and the model's T steps and D dims, as CheckPlanOptions for
// `first` (hold_frames and hold_dims included), step_iterations 1..max_iterations,
// step_candidates 1..first.candidates, window 0..T, observed_weight and goal_weight (0, 1000],
// goal_weight_schedule one of the enum's, command_smoothing 1..10. The error names the field,
// the value and the range.
absl::Status CheckOnlinePlanOptions(const OnlinePlanOptions& options, const PlanLimits& limits,
                                    int timesteps, int dims);

// One control step's outcome.
struct OnlineStep {
  int frame = 0;  // t, the last observed frame
  // The best candidate after this step: plan [T, D] raw holds the reconstruction of frames 0..t
  // and the plan of frames t+1..T-1; the loss terms of this step's objective (reconstruction
  // counts the scored observed frames and the goal); iterations: this step's.
  PlanResult result;
  // Frames t+1..T-1 to execute, raw [T-1-t, D]: with command_smoothing n the mean of the last n
  // steps' plans (this one's and the ones before; fewer at the start) on those frames, else
  // result.plan's rows. Empty after the last frame.
  Trajectory commands;
  // Root-mean-square error of the plan on the scored observed frames, raw units over every dim
  // (FM: of its one-step predictions from the observed frames before).
  double observed_rmse = 0;
};

// One robot's plan, step by step. Owns its variables and optimiser state; refers to the model,
// which must outlive it. Not thread-safe: one controller drives it.
class OnlinePlanner {
 public:
  // The first step: checks the options (against `limits`), the frame and the goal as Plan does
  // (`first_frame` as "initial"), then plans K candidates. CANCELLED as Plan.
  static absl::StatusOr<std::unique_ptr<OnlinePlanner>> Start(
      const Model& model, const VecX<double>& first_frame, const VecX<double>& goal,
      const OnlinePlanOptions& options, const PlanLimits& limits,
      const PlanProgressCallback& progress = nullptr, const PlanCancelled& cancelled = nullptr);

  ~OnlinePlanner();
  OnlinePlanner(const OnlinePlanner&) = delete;
  OnlinePlanner& operator=(const OnlinePlanner&) = delete;

  // The latest step (after Start: frame 0).
  const OnlineStep& last() const;
  int timesteps() const;
  // Whether frames are left to plan for: last().frame < T - 1.
  bool open() const;

  // `frame`: frame last().frame + 1 as observed, all D dims raw. Replans with step_iterations
  // iterations and returns the new step. INVALID_ARGUMENT naming the field ("observation[3] =
  // nan is not finite", wrong size, outside the codec range); FAILED_PRECONDITION once the last
  // frame has been observed or after a cancelled step; CANCELLED when `cancelled` says so
  // before an iteration (the planner is then spent: a session ends with it).
  absl::StatusOr<OnlineStep> Observe(const VecX<double>& frame,
                                     const PlanCancelled& cancelled = nullptr);

 private:
  struct State;
  explicit OnlinePlanner(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_ONLINE_PLANNER_H_
