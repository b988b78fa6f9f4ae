#include "models/online_planner.h"

#include <cmath>
#include <deque>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "base/thread_pool.h"
#include "models/autoregressive_planner.h"
#include "models/plan_frames.h"
#include "models/plan_loop.h"
#include "models/pvrnn_planner.h"

namespace glean::models {
namespace {

// Beyond this an observed frame outweighs the goal and the prior so far that the plan stops
// planning; the bound keeps the float sums far from overflow.
constexpr double kMaxObservedWeight = 1000;
// The same for the goal against the observed frames and the prior.
constexpr double kMaxGoalWeight = 1000;
// T-GLean blends its last 3 plans; beyond a few the commands lag what was observed.
constexpr int kMaxCommandSmoothing = 10;

// Root-mean-square error of `plan` on the scored observed frames, over every dim.
double ObservedRmse(const PlanFrames& frames, const Trajectory& plan) {
  double se = 0;
  int n = 0;
  for (int k = frames.window_first; k <= frames.last_observed(); ++k) {
    for (int j = 0; j < plan.cols(); ++j) {
      const double observed = k == 0 ? frames.initial[j] : frames.observed(k - 1, j);
      const double e = plan(k, j) - observed;
      se += e * e;
      ++n;
    }
  }
  return n > 0 ? std::sqrt(se / n) : 0.0;
}

// Frames t+1..T-1 of `plans` (the latest last, every one [T, D]), their mean frame by frame,
// summed from the oldest; one plan's rows as they are.
Trajectory MeanCommands(const std::deque<Trajectory>& plans, int t) {
  const int n = static_cast<int>(plans.back().rows()) - 1 - t;
  if (plans.size() == 1) return plans.back().bottomRows(n);
  Trajectory sum = plans.front().bottomRows(n);
  for (size_t i = 1; i < plans.size(); ++i) sum += plans[i].bottomRows(n);
  return sum / static_cast<double>(plans.size());
}

}  // namespace

absl::Status CheckOnlinePlanOptions(const OnlinePlanOptions& o, const PlanLimits& limits,
                                    int timesteps, int dims) {
  GLEAN_RETURN_IF_ERROR(CheckPlanOptions(o.first, limits, timesteps, dims));
  if (o.step_iterations < 1 || o.step_iterations > limits.max_iterations) {
    return absl::InvalidArgumentError(
        absl::StrCat("step_iterations = ", o.step_iterations, "; need 1..", limits.max_iterations));
  }
  if (o.step_candidates < 1 || o.step_candidates > o.first.candidates) {
    return absl::InvalidArgumentError(absl::StrCat("step_candidates = ", o.step_candidates,
                                                   "; need 1..", o.first.candidates,
                                                   " (the first plan's candidates)"));
  }
  if (!(o.observed_weight > 0 && o.observed_weight <= kMaxObservedWeight)) {
    return absl::InvalidArgumentError(absl::StrCat("observed_weight = ", o.observed_weight,
                                                   "; need (0, ", kMaxObservedWeight, "]"));
  }
  if (o.window < 0 || o.window > timesteps) {
    return absl::InvalidArgumentError(
        absl::StrCat("window = ", o.window, "; need 0..", timesteps, " (0: every observed frame)"));
  }
  if (!(o.goal_weight > 0 && o.goal_weight <= kMaxGoalWeight)) {
    return absl::InvalidArgumentError(
        absl::StrCat("goal_weight = ", o.goal_weight, "; need (0, ", kMaxGoalWeight, "]"));
  }
  if (o.goal_weight_schedule != GoalWeightSchedule::kConstant &&
      o.goal_weight_schedule != GoalWeightSchedule::kPerObservedFrame) {
    return absl::InvalidArgumentError(
        absl::StrCat("goal_weight_schedule = ", static_cast<int>(o.goal_weight_schedule),
                     "; need constant or per observed frame"));
  }
  if (o.command_smoothing < 1 || o.command_smoothing > kMaxCommandSmoothing) {
    return absl::InvalidArgumentError(absl::StrCat("command_smoothing = ", o.command_smoothing,
                                                   "; need 1..", kMaxCommandSmoothing,
                                                   " (1: the current plan only)"));
  }
  return absl::OkStatus();
}

// Everything a planner carries from step to step. Heap-allocated once: the family refers to
// `frames` and `options`, the loop to the family.
struct OnlinePlanner::State {
  State(const Model& m, const OnlinePlanOptions& o) : model(m), options(o) {}
  const Model& model;
  const OnlinePlanOptions options;
  PlanFrames frames;
  std::unique_ptr<PlanFamily> family;
  std::unique_ptr<PlanLoop> loop;
  uint64_t next_iteration = 0;   // every iteration of every step draws its own noise
  std::deque<Trajectory> plans;  // the last command_smoothing steps' plans, the latest last
  OnlineStep last;
  bool spent = false;  // a step was cancelled

  // After last.result and last.frame are set: the plan joins `plans`, and the commands and the
  // observed RMSE follow.
  void RecordPlan() {
    plans.push_back(last.result.plan);
    if (static_cast<int>(plans.size()) > options.command_smoothing) plans.pop_front();
    last.commands = MeanCommands(plans, last.frame);
    last.observed_rmse = ObservedRmse(frames, last.result.plan);
  }
};

OnlinePlanner::OnlinePlanner(std::unique_ptr<State> state) : state_(std::move(state)) {}
OnlinePlanner::~OnlinePlanner() = default;

absl::StatusOr<std::unique_ptr<OnlinePlanner>> OnlinePlanner::Start(
    const Model& model, const VecX<double>& first_frame, const VecX<double>& goal,
    const OnlinePlanOptions& options, const PlanLimits& limits,
    const PlanProgressCallback& progress, const PlanCancelled& cancelled) {
  const NetworkSpec& spec = model.spec;
  if (absl::Status s =
          CheckOnlinePlanOptions(options, limits, spec.timesteps, spec.codec.raw_dims());
      !s.ok()) {
    return s;
  }
  auto state = std::make_unique<State>(model, options);
  absl::StatusOr<PlanFrames> frames =
      EncodePlanFrames(spec, first_frame, goal, options.first.hold_frames, options.first.hold_dims);
  if (!frames.ok()) return frames.status();
  state->frames = *std::move(frames);
  state->frames.observed_weight = options.observed_weight;
  state->frames.goal_weight = options.goal_weight;
  state->frames.goal_weight_schedule = options.goal_weight_schedule;
  const PlanOptions& first = state->options.first;
  if (model.kind == ModelKind::kGlean) {
    state->family = MakePvrnnFamily(model, state->frames, first);
  } else {
    absl::StatusOr<std::unique_ptr<PlanFamily>> family =
        MakeAutoregressiveFamily(model, state->frames, first);
    if (!family.ok()) return family.status();
    state->family = *std::move(family);
  }
  // The first step is the offline plan, made by the same call, so the same plan bit for bit.
  const int threads = first.threads > 0 ? first.threads : ThreadPool::HardwareThreads();
  state->loop = std::make_unique<PlanLoop>(*state->family, state->frames, first.candidates,
                                           first.batch_shards, threads);
  GLEAN_ASSIGN_OR_RETURN(state->last.result, RunFirstPlan(*state->family, state->frames, first,
                                                          progress, cancelled, state->loop.get()));
  state->last.frame = 0;
  state->RecordPlan();
  // The first plan's iterations and its scoring pass drew the noise of 0..iterations.
  state->next_iteration = state->last.result.iterations + 1;
  // Later steps refine the best few: each has only a few iterations, too few to carry many
  // candidates, and the first step's ranking already says which are worth it.
  state->loop->Narrow(options.step_candidates, std::max(1, options.step_threads));
  return std::unique_ptr<OnlinePlanner>(new OnlinePlanner(std::move(state)));
}

const OnlineStep& OnlinePlanner::last() const { return state_->last; }
int OnlinePlanner::timesteps() const { return state_->model.spec.timesteps; }
bool OnlinePlanner::open() const { return state_->last.frame < timesteps() - 1; }

absl::StatusOr<OnlineStep> OnlinePlanner::Observe(const VecX<double>& frame,
                                                  const PlanCancelled& cancelled) {
  State& s = *state_;
  if (s.spent) {
    return absl::FailedPreconditionError("a step of this plan was cancelled; start a new one");
  }
  if (!open()) {
    return absl::FailedPreconditionError(
        absl::StrCat("frame ", timesteps() - 1,
                     ", the last, has been observed; nothing is left "
                     "to plan"));
  }
  if (absl::Status st = AddObservedFrame(s.model.spec, frame, s.options.window, &s.frames);
      !st.ok()) {
    return st;
  }
  s.loop->Retarget();
  const int iterations = s.options.step_iterations;
  if (absl::Status st =
          s.loop->Iterate(s.next_iteration, iterations, iterations, false, nullptr, cancelled)
              .status();
      !st.ok()) {
    s.spent = true;
    return st;
  }
  s.next_iteration += iterations;
  s.loop->Score(s.next_iteration++);
  s.last.frame = s.frames.last_observed();
  s.last.result = s.loop->Result(iterations, false);
  if (s.options.decode_posterior_mean) {
    s.last.result.plan = s.loop->DecodeBestAtMean();
    s.last.result.goal_deviation = GoalDeviation(s.frames, s.last.result.plan);
  }
  s.RecordPlan();
  return s.last;
}

}  // namespace glean::models
