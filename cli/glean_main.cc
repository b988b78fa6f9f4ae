// The glean command-line tool.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_split.h"
#include "cli/generate_command.h"
#include "cli/local_plan_backend.h"
#include "cli/plan_command.h"
#include "cli/remote_plan_backend.h"
#include "cli/train_command.h"
#include "experiments/arm_experiment.h"
#include "experiments/branching_experiment.h"

ABSL_FLAG(std::string, config, "", "train: the training config (protobuf text format)");
ABSL_FLAG(std::string, out, "",
          "train: the output directory; generate, plan: the CSV to write (generate: "
          "generated_<mode>.csv)");
ABSL_FLAG(bool, resume, false, "train: continue from <out>/checkpoint.pb");
ABSL_FLAG(int, threads, 0, "train: worker threads (0: all cores); results do not depend on it");
ABSL_FLAG(int64_t, stop_after_epoch, 0, "train: stop with a checkpoint at this epoch (0: never)");
ABSL_FLAG(std::string, model, "",
          "generate, plan: the model file; plan --server: the served model's name");
ABSL_FLAG(std::string, server, "",
          "plan: plan on this glean-server (host:port) instead of locally");
ABSL_FLAG(int64_t, version, 0, "plan --server: the model version (0: the highest)");
ABSL_FLAG(absl::Duration, deadline, absl::Minutes(10), "plan --server: the deadline of the plan");
ABSL_FLAG(std::string, mode, "prior", "generate: prior, posterior or target");
ABSL_FLAG(int, sequence, 0,
          "generate --mode target: the trained sequence whose A_1 starts every sample");
ABSL_FLAG(int, samples, 60, "generate: number of samples (prior and target modes)");
ABSL_FLAG(uint64_t, seed, 0, "generate, plan: noise seed");
ABSL_FLAG(std::string, init, "", "plan: CSV whose first row is the initial frame");
ABSL_FLAG(std::string, goal, "", "plan: CSV whose last row gives the goal");
ABSL_FLAG(int, iterations, 0, "plan: optimiser iterations (0: the model's default)");
ABSL_FLAG(double, rate, 0, "plan: plan adaptation rate (0: the model's default)");
ABSL_FLAG(int, candidates, 0, "plan: candidate plans (0: the model's default)");
ABSL_FLAG(int, hold_frames, 0,
          "plan, experiment arm: frames 1..N also score the held dims at their initial values, for "
          "a scene that stays put until the plan reaches it (0: the paper's plan)");
ABSL_FLAG(std::string, hold_dims, "",
          "plan: the dims --hold_frames holds, names or indices (experiment arm: the blocks)");
ABSL_FLAG(std::string, models, "",
          "experiment branching: comma-separated model files; experiment arm: served model names "
          "(empty: every 17-dim model)");
ABSL_FLAG(std::string, planner, "",
          "experiment arm: glean-server address(es), host:port[,host:port...]");
ABSL_FLAG(std::string, sim, "", "experiment arm: glean-sim address, host:port");
ABSL_FLAG(std::string, compare_glean, "",
          "experiment arm: the GLean model set against FM and SI (empty: the intermediate one)");
ABSL_FLAG(int, max_tests, 0, "experiment arm: use the first N test sequences (0: all)");
ABSL_FLAG(int, in_flight, 4, "experiment arm: plans requested at once");
ABSL_FLAG(std::string, model_repository, "",
          "experiment arm: the planners' model repository; given, the one-step look-ahead "
          "comparison (exp2compare) runs on its model files");
ABSL_FLAG(int, look_ahead_iterations, 0,
          "experiment arm: error-regression iterations per step of the look-ahead; 0: 100");
ABSL_FLAG(bool, closed_loop, false,
          "experiment arm: also run every job closed loop (replanning at every frame through a "
          "control session, driving a stepped episode), beside its first plan executed open loop");
ABSL_FLAG(int, step_iterations, 0,
          "experiment arm --closed_loop: iterations of every control step (0: the server's)");
ABSL_FLAG(int, step_candidates, 0,
          "experiment arm --closed_loop: candidates carried past the first step (0: the server's)");
ABSL_FLAG(int, window, 0,
          "experiment arm --closed_loop: observed frames each step scores (0: the server's, every "
          "one)");
ABSL_FLAG(double, observed_weight, 0,
          "experiment arm --closed_loop: each observed frame's weight against the goal, as a "
          "multiple of the first frame's (0: the server's)");
ABSL_FLAG(int, step_deadline_ms, 100,
          "experiment arm --closed_loop: the time a control step may take; later is a deadline "
          "miss (0: none)");
ABSL_FLAG(std::string, perturb, "",
          "experiment arm: FRAME:CM, the task block moved CM cm just before FRAME is observed, in "
          "the open and the closed run (e.g. 8:3; empty: none)");
ABSL_FLAG(std::string, test, "", "experiment: directory of test sequences (*.csv)");
ABSL_FLAG(std::string, center, "", "experiment branching: directory of centre-goal sequences");
ABSL_FLAG(std::string, train_data, "", "experiment branching: training data, for its plot");
ABSL_FLAG(int, runs, 10, "experiment: runs (seeds 0..runs-1) per test sequence");

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

// SIGINT and SIGTERM ask the running command to stop at its next check (a checkpoint, a
// cancelled plan, the runs so far kept).
const std::atomic<bool>* StopOnSignals() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  return &g_stop;
}

int Report(const absl::Status& status) {
  if (status.ok()) return 0;
  std::fprintf(stderr, "glean: %s\n", std::string(status.message()).c_str());
  return status.code() == absl::StatusCode::kCancelled ? 130 : 1;
}

// A command line that lacks a required flag: exit code 2.
int Missing(const char* command, const char* flags) {
  std::fprintf(stderr, "glean %s: %s required\n", command, flags);
  return 2;
}

std::vector<std::string> CommaList(const std::string& text) {
  return absl::StrSplit(text, ',', absl::SkipEmpty());
}

int ExperimentArm() {
  glean::experiments::ArmExperiment e;
  e.planners = CommaList(absl::GetFlag(FLAGS_planner));
  e.models = CommaList(absl::GetFlag(FLAGS_models));
  e.sim = absl::GetFlag(FLAGS_sim);
  e.test_dir = absl::GetFlag(FLAGS_test);
  e.out_dir = absl::GetFlag(FLAGS_out);
  e.compare_glean = absl::GetFlag(FLAGS_compare_glean);
  e.runs = absl::GetFlag(FLAGS_runs);
  e.max_tests = absl::GetFlag(FLAGS_max_tests);
  e.iterations = absl::GetFlag(FLAGS_iterations);
  e.hold_frames = absl::GetFlag(FLAGS_hold_frames);
  e.in_flight = absl::GetFlag(FLAGS_in_flight);
  e.model_repository = absl::GetFlag(FLAGS_model_repository);
  e.look_ahead_iterations = absl::GetFlag(FLAGS_look_ahead_iterations);
  e.resume = absl::GetFlag(FLAGS_resume);
  e.closed_loop = absl::GetFlag(FLAGS_closed_loop);
  e.step_iterations = absl::GetFlag(FLAGS_step_iterations);
  e.step_candidates = absl::GetFlag(FLAGS_step_candidates);
  e.window = absl::GetFlag(FLAGS_window);
  e.observed_weight = absl::GetFlag(FLAGS_observed_weight);
  e.step_deadline = absl::Milliseconds(absl::GetFlag(FLAGS_step_deadline_ms));
  absl::StatusOr<glean::experiments::PerturbSpec> perturb =
      glean::experiments::ParsePerturb(absl::GetFlag(FLAGS_perturb));
  if (!perturb.ok()) return Report(perturb.status());
  e.perturb = *perturb;
  if (e.planners.empty() || e.sim.empty() || e.test_dir.empty() || e.out_dir.empty()) {
    return Missing("experiment arm", "--planner, --sim, --test and --out are");
  }
  e.stop_requested = StopOnSignals();
  return Report(glean::experiments::RunArmExperiment(e));
}

int ExperimentBranching() {
  glean::experiments::BranchingExperiment e;
  e.model_paths = CommaList(absl::GetFlag(FLAGS_models));
  e.test_dir = absl::GetFlag(FLAGS_test);
  e.center_dir = absl::GetFlag(FLAGS_center);
  e.train_data = absl::GetFlag(FLAGS_train_data);
  e.out_dir = absl::GetFlag(FLAGS_out);
  e.runs = absl::GetFlag(FLAGS_runs);
  e.threads = absl::GetFlag(FLAGS_threads);
  if (e.model_paths.empty() || e.test_dir.empty() || e.out_dir.empty()) {
    return Missing("experiment branching", "--models, --test and --out are");
  }
  return Report(glean::experiments::RunBranchingExperiment(e));
}

int Train() {
  glean::cli::TrainCommand c;
  c.config_path = absl::GetFlag(FLAGS_config);
  c.out_dir = absl::GetFlag(FLAGS_out);
  c.resume = absl::GetFlag(FLAGS_resume);
  c.threads = absl::GetFlag(FLAGS_threads);
  c.stop_after_epoch = absl::GetFlag(FLAGS_stop_after_epoch);
  if (c.config_path.empty() || c.out_dir.empty()) return Missing("train", "--config and --out are");
  c.stop_requested = StopOnSignals();
  return Report(glean::cli::RunTrain(c));
}

int Generate() {
  glean::cli::GenerateCommand c;
  c.model_path = absl::GetFlag(FLAGS_model);
  c.mode = absl::GetFlag(FLAGS_mode);
  c.sequence = absl::GetFlag(FLAGS_sequence);
  c.samples = absl::GetFlag(FLAGS_samples);
  c.seed = absl::GetFlag(FLAGS_seed);
  c.out_path = absl::GetFlag(FLAGS_out);
  if (c.model_path.empty()) return Missing("generate", "--model is");
  return Report(glean::cli::RunGenerate(c));
}

// `glean plan`, on a local model file or, with --server, on a served model.
int Plan() {
  const std::string server = absl::GetFlag(FLAGS_server);
  const std::string model = absl::GetFlag(FLAGS_model);
  glean::cli::PlanCommand c;
  c.init_csv = absl::GetFlag(FLAGS_init);
  c.goal_csv = absl::GetFlag(FLAGS_goal);
  c.seed = absl::GetFlag(FLAGS_seed);
  c.iterations = absl::GetFlag(FLAGS_iterations);
  c.rate = absl::GetFlag(FLAGS_rate);
  c.candidates = absl::GetFlag(FLAGS_candidates);
  c.hold_frames = absl::GetFlag(FLAGS_hold_frames);
  c.hold_dims = absl::GetFlag(FLAGS_hold_dims);
  c.out_csv = absl::GetFlag(FLAGS_out);
  if (model.empty() || c.init_csv.empty() || c.goal_csv.empty()) {
    return Missing(server.empty() ? "plan" : "plan --server", "--model, --init and --goal are");
  }
  c.stop_requested = StopOnSignals();
  absl::StatusOr<std::unique_ptr<glean::cli::PlanBackend>> backend;
  if (server.empty()) {
    backend = glean::cli::LocalPlanBackend::Open(model, absl::GetFlag(FLAGS_threads));
  } else {
    // A served plan also writes its JSON and plot, by default as plan.{csv,json,svg}.
    if (c.out_csv.empty()) c.out_csv = "plan.csv";
    c.json_and_svg = true;
    backend = glean::cli::RemotePlanBackend::Connect(server, model, absl::GetFlag(FLAGS_version),
                                                     absl::GetFlag(FLAGS_deadline));
  }
  if (!backend.ok()) return Report(backend.status());
  return Report(glean::cli::RunPlan(c, backend->get()));
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "glean <command> [flags]\n"
      "  train     --config FILE --out DIR [--resume]\n"
      "  generate  --model FILE --mode prior|posterior|target [--sequence N] [--samples 60] [--out "
      "CSV]\n"
      "  plan      --model FILE --init CSV --goal CSV [--seed S] [--out CSV]\n"
      "  plan      --server HOST:PORT --model NAME --init CSV --goal CSV [--seed S] [--out CSV]\n"
      "  experiment branching --models A,B,C --test DIR --out DIR [--runs 10]\n"
      "  experiment arm --planner HOST:PORT[,...] --sim HOST:PORT --test DIR --out DIR [--runs 10] "
      "[--resume] [--model_repository DIR] [--closed_loop] [--perturb FRAME:CM]");
  std::vector<char*> args = absl::ParseCommandLine(argc, argv);
  const std::map<std::string, std::function<int()>> commands = {
      {"train", Train}, {"generate", Generate}, {"plan", Plan}};
  const std::map<std::string, std::function<int()>> experiments = {
      {"arm", ExperimentArm}, {"branching", ExperimentBranching}};
  if (args.size() == 3 && std::string(args[1]) == "experiment") {
    auto it = experiments.find(args[2]);
    if (it == experiments.end()) {
      std::fprintf(stderr, "glean experiment: unknown experiment '%s' (have: branching, arm)\n",
                   args[2]);
      return 2;
    }
    return it->second();
  }
  if (args.size() != 2) {
    std::fprintf(stderr, "%s\n", absl::ProgramUsageMessage().data());
    return 2;
  }
  auto it = commands.find(args[1]);
  if (it == commands.end()) {
    std::fprintf(stderr, "glean: unknown command '%s'\n%s\n", args[1],
                 absl::ProgramUsageMessage().data());
    return 2;
  }
  return it->second();
}
