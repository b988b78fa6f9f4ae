// `glean experiment branching` and `glean experiment arm`: their flags and runs.
#include <memory>
#include <string>

#include "cli/connection_flags.h"
#include "cli/subcommands.h"
#include "experiments/arm_experiment.h"
#include "experiments/branching_experiment.h"

namespace glean::cli {
namespace {

struct BranchingFlags {
  experiments::BranchingExperiment experiment;
  std::string models;
};

struct ArmFlags {
  experiments::ArmExperiment experiment;
  std::string planners;
  std::string models;
  int step_deadline_ms = 100;
  std::string goal_weight_schedule;
  std::string perturb;
  // Read only when given (--warm_start, --warm_start=false): unset leaves sessions to their
  // model's defaults.
  bool warm_start = false;
  CLI::Option* warm_start_flag = nullptr;
  ConnectionFlags connection;
};

int RunArm(ArmFlags& f) {
  experiments::ArmExperiment& e = f.experiment;
  e.planners = CommaList(f.planners);
  e.models = CommaList(f.models);
  e.step_deadline = absl::Milliseconds(f.step_deadline_ms);
  if (f.warm_start_flag->count() > 0) e.warm_start = f.warm_start;
  absl::StatusOr<client::GoalWeightSchedule> schedule =
      experiments::ParseGoalWeightSchedule(f.goal_weight_schedule);
  if (!schedule.ok()) return Report(schedule.status());
  e.goal_weight_schedule = *schedule;
  absl::StatusOr<experiments::PerturbSpec> perturb = experiments::ParsePerturb(f.perturb);
  if (!perturb.ok()) return Report(perturb.status());
  e.perturb = *perturb;
  absl::StatusOr<client::ConnectionOptions> connection = MakeConnectionOptions(f.connection);
  if (!connection.ok()) return Report(connection.status());
  e.connection = *connection;
  e.stop_requested = StopOnSignals();
  return Report(experiments::RunArmExperiment(e));
}

// The closed-loop flags of `experiment arm`, in their own group of its --help.
void AddClosedLoopFlags(CLI::App* app, ArmFlags* f) {
  experiments::ArmExperiment& e = f->experiment;
  const char* group = "Closed loop";
  app->add_flag("--closed_loop", e.closed_loop,
                "also run every job closed loop (replanning at every frame through a control "
                "session, driving a stepped episode), beside its first plan executed open loop")
      ->group(group);
  app->add_option(
         "--step_iterations", e.step_iterations,
         "iterations of every control step after the first (0: the model's plan defaults')")
      ->capture_default_str()
      ->group(group);
  app->add_option("--step_candidates", e.step_candidates,
                  "candidates carried past the first step (0: the server's)")
      ->capture_default_str()
      ->group(group);
  app->add_option("--window", e.window,
                  "observed frames each step scores (0: the server's, every one)")
      ->capture_default_str()
      ->group(group);
  app->add_option("--observed_weight", e.observed_weight,
                  "each observed frame's weight against the goal, as a multiple of the first "
                  "frame's (0: the server's)")
      ->capture_default_str()
      ->group(group);
  app->add_option("--goal_weight", e.goal_weight,
                  "the goal's weight in every control step after the first, as a multiple of "
                  "its weight in the first plan (0: the server's)")
      ->capture_default_str()
      ->group(group);
  app->add_option("--goal_weight_schedule", f->goal_weight_schedule,
                  "constant: the goal weighs goal_weight times its first weight; "
                  "per_observed_frame: that times observed_weight and the observed frames "
                  "scored (none: the server's)")
      ->group(group);
  app->add_option("--command_smoothing", e.command_smoothing,
                  "the commands are the mean of the last N control steps' plans (0: the "
                  "server's; 1: the current plan)")
      ->capture_default_str()
      ->group(group);
  app->add_flag("--decode_posterior_mean", e.decode_posterior_mean,
                "decode each control step's plan with the posterior at its mean, not the "
                "scoring pass's noise draw (unset: the server's)")
      ->group(group);
  app->add_option("--step_deadline_ms", f->step_deadline_ms,
                  "the time a control step may take; later is a deadline miss (0: none)")
      ->capture_default_str()
      ->group(group);
}

}  // namespace

Subcommand AddExperimentBranching(CLI::App* experiment) {
  auto f = std::make_shared<BranchingFlags>();
  experiments::BranchingExperiment& e = f->experiment;
  CLI::App* app = experiment->add_subcommand(
      "branching", "The paper's 2D branching experiment on model files: tables, results, plots");
  app->add_option("--models", f->models, "comma-separated model files")->required();
  app->add_option("--test", e.test_dir, "directory of test sequences (*.csv)")->required();
  app->add_option("--out", e.out_dir, "the output directory")->required();
  app->add_option("--center", e.center_dir, "directory of centre-goal sequences");
  app->add_option("--train_data", e.train_data, "training data, for its plot");
  app->add_option("--runs", e.runs, "runs (seeds 0..runs-1) per test sequence")
      ->capture_default_str();
  app->add_option("--threads", e.threads, "worker threads (0: all cores)")->capture_default_str();
  app->add_option("--iterations", e.iterations,
                  "iterations per plan (0: each model's default; warm, its warm default)")
      ->capture_default_str();
  app->add_option("--candidates", e.candidates,
                  "candidates per plan (0: each model's default; warm, its warm default)")
      ->capture_default_str();
  app->add_flag("--warm_start", e.warm_start,
                "plans start from the model's training sequences nearest the first frame and "
                "the goal");
  app->add_option("--stop_window", e.stop_window,
                  "plans stop once the lowest loss improved by under 0.001 of itself over this "
                  "many iterations (0: every iteration runs)")
      ->capture_default_str();
  return {app, [f] {
            f->experiment.model_paths = CommaList(f->models);
            return Report(experiments::RunBranchingExperiment(f->experiment));
          }};
}

Subcommand AddExperimentArm(CLI::App* experiment) {
  auto f = std::make_shared<ArmFlags>();
  experiments::ArmExperiment& e = f->experiment;
  CLI::App* app = experiment->add_subcommand(
      "arm", "The paper's arm experiment: plans from glean-server executed in glean-sim");
  app->add_option("--planner", f->planners, "glean-server address(es), host:port[,host:port...]")
      ->required();
  app->add_option("--sim", e.sim, "glean-sim address, host:port")->required();
  app->add_option("--test", e.test_dir, "directory of test sequences (glean-sim generate)")
      ->required();
  app->add_option("--out", e.out_dir, "the output directory")->required();
  app->add_option("--models", f->models, "served model names (empty: every 17-dim model)");
  app->add_option("--compare_glean", e.compare_glean,
                  "the GLean model set against FM and SI (empty: the intermediate one)");
  app->add_option("--runs", e.runs, "runs (seeds 0..runs-1) per test sequence")
      ->capture_default_str();
  app->add_option("--max_tests", e.max_tests, "use the first N test sequences (0: all)")
      ->capture_default_str();
  app->add_option("--iterations", e.iterations,
                  "optimiser iterations per plan (0: each model's default)")
      ->capture_default_str();
  app->add_option("--candidates", e.candidates,
                  "candidates per plan and first plan (0: each model's default)")
      ->capture_default_str();
  app->add_option("--hold_frames", e.hold_frames,
                  "frames 1..N also score the blocks at their initial values (0: the paper's "
                  "plan)")
      ->capture_default_str();
  f->warm_start_flag = app->add_flag(
      "--warm_start", f->warm_start,
      "plans start from the model's training sequences nearest the scene and the goal "
      "(GLean, SI); --warm_start=false keeps sessions cold (unset: plans cold, sessions "
      "as their model's defaults say)");
  app->add_option("--stop_window", e.stop_window,
                  "plans stop once the lowest loss improved by under --stop_tolerance of itself "
                  "over this many iterations (0: every iteration runs)")
      ->capture_default_str();
  app->add_option("--stop_tolerance", e.stop_tolerance,
                  "the relative improvement --stop_window asks for (0: 0.001)")
      ->capture_default_str();
  app->add_option("--in_flight", e.in_flight, "plans requested at once")->capture_default_str();
  app->add_option("--model_repository", e.model_repository,
                  "the planners' model repository; given, the one-step look-ahead comparison "
                  "(exp2compare) runs on its model files");
  app->add_option("--look_ahead_iterations", e.look_ahead_iterations,
                  "error-regression iterations per step of the look-ahead (0: 100)")
      ->capture_default_str();
  app->add_flag("--resume", e.resume, "skip the runs already in <out>/runs.tsv");
  app->add_option("--perturb", f->perturb,
                  "FRAME:CM, the task block moved CM cm just before FRAME is observed, in the "
                  "open and the closed run (e.g. 8:3; empty: none)");
  AddClosedLoopFlags(app, f.get());
  AddConnectionFlags(app, &f->connection);
  return {app, [f] { return RunArm(*f); }};
}

}  // namespace glean::cli
