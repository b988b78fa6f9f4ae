// The planning API: plan generation for a model of any kind. GLean (docs/numerics.md sec. 5):
// with every weight frozen, infer the adaptation variables A of K candidate plans that maximise
// the estimated lower bound on the initial frame and the goal, then decode the best candidate's
// whole sequence. The baseline kinds FM and SI plan through the same entry point with their own
// plan variables (autoregressive_planner.h); all kinds run on one loop (plan_loop.h).
#ifndef GLEAN_MODELS_PLAN_H_
#define GLEAN_MODELS_PLAN_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "models/eigen_types.h"
#include "models/model.h"

namespace glean::models {

// When a plan's iterations end before `iterations` (PlanOptions::stop_window): once the lowest
// loss seen has improved by less than tolerance x its magnitude over the last `window`
// iterations. window 0: every iteration runs.
struct StopRule {
  int window = 0;
  double tolerance = 1e-3;
};

// Why a plan's iterations ended.
enum class StopReason {
  kIterations,  // all the iterations asked for ran
  kConverged,   // the stop rule ended them early
};

// "iterations" or "converged", as the wire and the CLI say it.
const char* StopReasonName(StopReason reason);

struct PlanOptions {
  int iterations = 500;  // the most a plan runs (the stop rule may end it sooner)
  double rate = 0.05;    // Adam learning rate for the plan variables; epsilon is rate / 10
  int candidates = 60;
  uint64_t seed = 0;
  int progress_interval = 10;   // iterations between progress reports (and cancellation checks)
  bool all_candidates = false;  // also decode every candidate
  bool progress_plan = false;   // progress reports carry the best candidate's decoded plan
  int batch_shards = 2;         // fixed split of the candidates; results do not depend on threads
  int threads = 0;              // 0: the hardware threads
  // Beyond the paper: frames 1..hold_frames also score hold_dims at their initial values, for a
  // scene known to stay put until the plan reaches it (0: frames 0 and T-1 only, the paper's).
  int hold_frames = 0;
  std::vector<int> hold_dims;
  // Beyond the paper (warm_start.h): the candidates start from the plan variables the model
  // inferred for its training sequences nearest the request, candidate k from the k-th nearest,
  // instead of from A = 0. GLean and SI; an FM model holds none.
  bool warm_start = false;
  // The stop rule (StopRule): 0 runs every iteration, as the paper.
  int stop_window = 0;
  double stop_tolerance = StopRule().tolerance;
};

// What a plan may ask for. The defaults are what a service can expose to any caller: a plan at
// the limits (20000 iterations of 1024 arm candidates) takes minutes and a few hundred MB, not
// more, while the paper's plans (1000 x 120) and every local run and experiment fit well inside.
// A rate above 1 only makes Adam's steps on A jump across the prior. glean-server's flags set
// these.
struct PlanLimits {
  int max_iterations = 20000;
  int max_candidates = 1024;
  double max_rate = 1.0;
};

// The options against the limits and the model's T steps and D dims: iterations, rate,
// candidates, progress_interval, batch_shards, hold_frames, hold_dims, stop_window (0..
// iterations) and stop_tolerance ([0, 1)). The error names the field, the value and the range.
// Whether the model can warm start is the plan's check (Plan, OnlinePlanner::Start).
absl::Status CheckPlanOptions(const PlanOptions& options, const PlanLimits& limits, int timesteps,
                              int dims);

// A model's plan defaults against the default PlanLimits (iterations, rate, candidates,
// step_iterations; warm_candidates and warm_iterations may be 0), so
// that a model file never carries a plan no server would run. The error names
// "plan_defaults.<field>" and the value.
absl::Status CheckPlanDefaults(const PlanDefaults& defaults);

// The options a model carries (PlanDefaults) as PlanOptions, cold.
PlanOptions DefaultPlanOptions(const Model& model);

// Whether the model holds the plan variables it inferred for its training sequences, which a
// warm start starts from (GLean and SI do; FM plans motor commands).
bool HoldsTrainedPlanVariables(const Model& model);

// Whether the model's control sessions start warm when a ControlStart does not say: it carries
// warm defaults (plan_defaults.warm_iterations) and trained plan variables.
bool WarmStartsByDefault(const Model& model);

struct PlanProgress {
  int iteration = 0;     // iterations done
  double best_loss = 0;  // lowest candidate loss (negative estimated lower bound)
  double mean_loss = 0;
  double goal_deviation = 0;  // GD: the best candidate's squared error at the last frame, goal dims
  double kld = 0;             // the best candidate's KL(q||p), summed over units, layers and steps
  Trajectory best_plan;       // [T, D] raw, after this iteration's update; only with progress_plan
};

// Returns false to stop the plan (it then ends CANCELLED).
using PlanProgressCallback = std::function<bool(const PlanProgress&)>;
// Asked before every iteration (a deadline, a client gone); true ends the plan CANCELLED.
using PlanCancelled = std::function<bool()>;

struct PlanResult {
  Trajectory plan;  // [T, D] raw units (expectation decoding, as the reference)
  int best_candidate = 0;
  double loss = 0;                 // the best candidate's loss: reconstruction - sum of REG
  double reconstruction = 0;       // its weighted reconstruction term at the scored frames
  std::vector<double> complexity;  // per layer, its weighted complexity term (>= 0)
  double kld_sum = 0;              // KLD_pq: unweighted KL(q||p) over units, layers and steps
  double kld_mean = 0;             // the same averaged over steps
  MatR<double> kld_per_step;       // [T, L] unweighted KL per step and layer
  double goal_deviation = 0;       // GD: squared Euclidean error at the last step, goal dims
  int iterations = 0;              // the iterations run
  StopReason stop_reason = StopReason::kIterations;
  std::vector<double> candidate_loss;  // per candidate
  std::vector<Trajectory> candidates;  // every candidate's plan, if asked
};

// `initial`: the first frame, all D dims, raw. `goal`: the goal's raw values for the model's goal
// dims (all D when it has none), in that order. Dispatches on model.kind; for FM the KLD and
// complexity fields are 0. Errors name the field and the value (the options as
// CheckPlanOptions with `limits`); a plan that misses its goal is a result, not an error.
absl::StatusOr<PlanResult> Plan(const Model& model, const VecX<double>& initial,
                                const VecX<double>& goal, const PlanOptions& options,
                                const PlanLimits& limits,
                                const PlanProgressCallback& progress = nullptr,
                                const PlanCancelled& cancelled = nullptr);

// The same with the default PlanLimits.
absl::StatusOr<PlanResult> Plan(const Model& model, const VecX<double>& initial,
                                const VecX<double>& goal, const PlanOptions& options,
                                const PlanProgressCallback& progress = nullptr,
                                const PlanCancelled& cancelled = nullptr);

}  // namespace glean::models

#endif  // GLEAN_MODELS_PLAN_H_
