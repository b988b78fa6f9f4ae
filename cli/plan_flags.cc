// `glean plan`: its flags, and the run on a local model file or, with --server, a served model.
#include <memory>
#include <string>

#include "cli/connection_flags.h"
#include "cli/local_plan_backend.h"
#include "cli/plan_command.h"
#include "cli/remote_plan_backend.h"
#include "cli/subcommands.h"
#include "flags/flag_types.h"

namespace glean::cli {
namespace {

struct PlanFlags {
  PlanCommand command;
  std::string model;
  std::string server;
  int64_t model_version = 0;
  absl::Duration deadline = absl::Minutes(10);
  int threads = 0;
  bool warm_start = false;  // sent only when given: unset, the request says nothing (cold)
  CLI::Option* warm_start_flag = nullptr;
  ConnectionFlags connection;
};

int RunPlanFlags(PlanFlags& f) {
  PlanCommand& c = f.command;
  c.stop_requested = StopOnSignals();
  if (f.warm_start_flag->count() > 0) c.options.warm_start = f.warm_start;
  absl::StatusOr<std::unique_ptr<PlanBackend>> backend;
  if (f.server.empty()) {
    backend = LocalPlanBackend::Open(f.model, f.threads);
  } else {
    absl::StatusOr<client::ConnectionOptions> connection = MakeConnectionOptions(f.connection);
    if (!connection.ok()) return Report(connection.status());
    connection->deadline = f.deadline;
    // A served plan also writes its JSON and plot, by default as plan.{csv,json,svg}.
    if (c.out_csv.empty()) c.out_csv = "plan.csv";
    c.json_and_svg = true;
    backend = RemotePlanBackend::Connect(f.server, f.model, f.model_version, *connection);
  }
  if (!backend.ok()) return Report(backend.status());
  return Report(RunPlan(c, backend->get()));
}

}  // namespace

Subcommand AddPlan(CLI::App* parent) {
  auto f = std::make_shared<PlanFlags>();
  PlanCommand& c = f->command;
  CLI::App* app = parent->add_subcommand(
      "plan",
      "A GLean plan from the first frame of --init to the goal in the last frame of --goal, with "
      "a model file or, with --server, a served model");
  app->add_option("--model", f->model, "the model file; with --server: the served model's name")
      ->required();
  app->add_option("--init", c.init_csv, "CSV whose first row is the initial frame")->required();
  app->add_option("--goal", c.goal_csv, "CSV whose last row gives the goal")->required();
  app->add_option("--out", c.out_csv,
                  "the plan's CSV (default: none; with --server: plan.csv, with its .json and "
                  ".svg beside it)");
  app->add_option("--seed", c.options.seed, "noise seed")
      ->check(flags::NotNegative())
      ->capture_default_str();
  app->add_option("--iterations", c.options.iterations,
                  "optimiser iterations (0: the model's default)")
      ->capture_default_str();
  app->add_option("--rate", c.options.rate, "plan adaptation rate (0: the model's default)")
      ->capture_default_str();
  app->add_option("--candidates", c.options.candidates, "candidate plans (0: the model's default)")
      ->capture_default_str();
  app->add_option("--hold_frames", c.options.hold_frames,
                  "frames 1..N also score --hold_dims at their initial values, for a scene that "
                  "stays put until the plan reaches it (0: the paper's plan)")
      ->capture_default_str();
  app->add_option("--hold_dims", c.hold_dims, "the dims --hold_frames holds, names or indices");
  f->warm_start_flag =
      app->add_flag("--warm_start", f->warm_start,
                    "start the candidates from the model's training sequences nearest the initial "
                    "frame and the goal (GLean, SI)");
  app->add_option("--stop_window", c.options.stop_window,
                  "stop once the lowest loss improved by under --stop_tolerance of itself over "
                  "this many iterations (0: run every iteration)")
      ->capture_default_str();
  app->add_option("--stop_tolerance", c.options.stop_tolerance,
                  "the relative improvement --stop_window asks for (0: 0.001)")
      ->capture_default_str();
  app->add_option("--threads", f->threads, "local plan: worker threads (0: all cores)")
      ->capture_default_str();
  app->add_option("--server", f->server, "plan on this glean-server (host:port) instead of locally")
      ->group("Served plan");
  app->add_option("--model_version", f->model_version,
                  "--server: the served model's version (0: the highest)")
      ->capture_default_str()
      ->group("Served plan");
  flags::AddDuration(app, "--deadline", &f->deadline, "--server: the deadline of the plan")
      ->group("Served plan");
  AddConnectionFlags(app, &f->connection);
  return {app, [f] { return RunPlanFlags(*f); }};
}

}  // namespace glean::cli
