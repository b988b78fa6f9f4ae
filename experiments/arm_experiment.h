// `glean experiment arm`: the paper's simulator-in-the-loop arm experiment (sec. 3.2-3.3). Plans
// come from one or more glean-servers, are executed in glean-sim, and are scored against the
// demonstrations; tables and plots like the paper's.
#ifndef GLEAN_EXPERIMENTS_ARM_EXPERIMENT_H_
#define GLEAN_EXPERIMENTS_ARM_EXPERIMENT_H_

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "client/control_session.h"
#include "client/planner_client.h"
#include "experiments/arm_job.h"
#include "experiments/arm_perturbation.h"

namespace glean::experiments {

struct ArmExperiment {
  std::vector<std::string> planners;  // host:port of each glean-server; plans spread round robin
  std::string sim;                    // host:port of glean-sim
  // TLS and token for the planners and the sim. The experiment sets retry_plan_streams itself:
  // its plans are to survive a restarting server.
  client::ConnectionOptions connection;
  std::string test_dir;             // test.csv and test_scenes.csv (glean-sim generate)
  std::vector<std::string> models;  // served model names; empty: every 17-dim model served
  // The GLean model set against FM and SI in the comparison tables; empty: the served GLean
  // model with the paper's intermediate meta-prior (the last, if several).
  std::string compare_glean;
  std::string out_dir;
  int runs = 10;       // seeds 0..runs-1 per test sequence
  int max_tests = 0;   // 0: every test sequence
  int iterations = 0;  // 0: each model's default
  int candidates = 0;  // 0: each model's default
  // Beyond the paper: plans (and a session's first plan) start from the model's nearest trained
  // sequences, and stop early by the stop rule (PlanOptions' stop_window, stop_tolerance).
  // Unset: plans cold, sessions as their model's defaults say (models::WarmStartsByDefault).
  std::optional<bool> warm_start;
  int stop_window = 0;
  double stop_tolerance = 0;
  // Beyond the paper: plans also score the blocks' xyz (dims 11-16) at their initial values over
  // frames 1..hold_frames, since the blocks stay put until the arm reaches them; closed loop,
  // the control session holds them too until they are observed. 0: the paper's.
  int hold_frames = 0;
  int in_flight = 4;  // plans requested at once (closed loop: episodes driven at once)
  // Beyond the paper: every job also runs closed loop, replanning at every frame from what the
  // simulator observed (a control session on glean-server driving a stepped episode), beside
  // the open-loop execution of its first plan.
  bool closed_loop = false;
  // The control session's later steps; 0: the server's defaults.
  int step_iterations = 0;
  int step_candidates = 0;
  int window = 0;
  double observed_weight = 0;
  double goal_weight = 0;
  client::GoalWeightSchedule goal_weight_schedule = client::GoalWeightSchedule::kServerDefault;
  int command_smoothing = 0;
  bool decode_posterior_mean = false;                      // false: the server's decoding
  absl::Duration step_deadline = absl::Milliseconds(100);  // a frame; 0: none
  // The task block moved perturb.cm cm just before frame perturb.frame is observed, in the open
  // and in the closed run (arm_perturbation.h says which way). 0: no perturbation.
  PerturbSpec perturb;
  // The planners' model repository (<dir>/<name>/<version>/model.pb); given, the one-step
  // look-ahead comparison exp2compare runs on the comparison set's model files in this process.
  std::string model_repository;
  int look_ahead_iterations = 0;  // error-regression iterations per window; 0: the default
  bool resume = false;            // skip the runs already in <out>/runs.tsv
  const std::atomic<bool>* stop_requested = nullptr;
};

// The dims that ArmExperiment::hold_frames holds: both blocks' xyz.
std::vector<int> ArmHeldDims();

// A job's plan options, of its open-loop plan and of its session's first plan alike: the
// experiment's iterations and held frames (ArmHeldDims), the run as the seed.
client::PlanOptions ArmPlanOptions(const ArmExperiment& ex, const ArmJob& job);

// A goal weight schedule as --goal_weight_schedule spells it: "constant", "per_observed_frame"
// ("": the server's default). INVALID_ARGUMENT names the value.
absl::StatusOr<client::GoalWeightSchedule> ParseGoalWeightSchedule(absl::string_view name);
// The inverse: "", "constant" or "per_observed_frame".
const char* GoalWeightScheduleName(client::GoalWeightSchedule schedule);

// Writes <out>/runs.tsv (one line per run, as it finishes; a closed-loop job writes its open and
// its closed run), look_ahead.tsv (with a model repository), tables.md, tables.csv,
// results.json and SVG plots; prints the tables.
absl::Status RunArmExperiment(const ArmExperiment& experiment);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_EXPERIMENT_H_
