// glean-server: holds trained models and streams GLean plans over gRPC. Parses its flags (CLI11,
// as every glean binary) and runs the daemon with the wiring both daemons share.
#include <memory>
#include <optional>

#include "CLI/CLI.hpp"
#include "base/version.h"
#include "flags/flag_types.h"
#include "flags/parse_command_line.h"
#include "rpc/daemon_flags.h"
#include "rpc/run_daemon.h"
#include "server/planner_daemon.h"

namespace {

void AddServerFlags(CLI::App* app, glean::server::DaemonOptions* o) {
  app->add_option("--model_repository", o->model_repository,
                  "directory of <model>/<version>/model.pb")
      ->capture_default_str();
  app->add_option("--planner_threads", o->planner_threads,
                  "plans run at once, one thread each (0: the cores)")
      ->capture_default_str();
  app->add_option("--threads_per_plan", o->threads_per_plan,
                  "threads inside one plan, 1 or 2: 2 halves an idle server's latency, 1 gives the "
                  "most plans per second under load; plans do not depend on it")
      ->capture_default_str();
  app->add_option("--queue_capacity", o->queue_capacity, "plans that may wait for a planner thread")
      ->capture_default_str();
  glean::flags::AddDuration(
      app, "--poll_interval", &o->poll_interval,
      "how often the repository is rescanned for new and removed versions (0: never)");
  glean::flags::AddDuration(app, "--drain_timeout", &o->drain_timeout,
                            "on SIGTERM/SIGINT, how long accepted plans may still run");
  app->add_option("--max_plans_per_caller", o->max_plans_per_caller,
                  "plans one caller may have queued or running; -1: with tokens one less than the "
                  "planner threads (at least 1), without tokens no limit; 0: no limit")
      ->capture_default_str();
  glean::flags::AddDuration(
      app, "--max_plan_time", &o->max_plan_time,
      "the longest one plan may plan (queue time aside); longer ends DEADLINE_EXCEEDED");
  app->add_option("--max_sessions", o->max_sessions,
                  "Control sessions open at once; one more is refused RESOURCE_EXHAUSTED")
      ->capture_default_str();
  glean::flags::AddDuration(
      app, "--control_idle_timeout", &o->control_idle_timeout,
      "a Control session that sends no message for this long ends DEADLINE_EXCEEDED");
  const char* kLimits = "Plan limits";
  app->add_option("--max_iterations", o->limits.max_iterations,
                  "the most optimiser iterations a request may ask for")
      ->capture_default_str()
      ->group(kLimits);
  app->add_option("--max_candidates", o->limits.max_candidates,
                  "the most candidate plans a request may ask for")
      ->capture_default_str()
      ->group(kLimits);
  app->add_option("--max_rate", o->limits.max_rate,
                  "the highest plan adaptation rate a request may ask for")
      ->capture_default_str()
      ->group(kLimits);
  glean::rpc::AddDaemonFlags(app, &o->ports);
  app->add_option("--admin_token_file", o->ports.security.tokens.admin_token_file,
                  "file of admin bearer tokens (as --auth_token_file) for glean.v1.PlannerAdmin; "
                  "without it admin calls need a loopback caller")
      ->group("Security");
}

}  // namespace

int main(int argc, char** argv) {
  glean::server::DaemonOptions options;
  options.version = GLEAN_VERSION;
  CLI::App app("glean-server: holds trained models and streams GLean plans over gRPC",
               "glean-server");
  app.set_version_flag("--version", glean::VersionLine("glean-server"));
  // A flag given twice takes its last value, so that arguments override an image's entrypoint.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  AddServerFlags(&app, &options);
  if (std::optional<int> exit_code = glean::flags::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  return glean::rpc::RunDaemon("glean-server", options.version,
                               [&options]() -> absl::StatusOr<std::unique_ptr<glean::rpc::Daemon>> {
                                 return glean::server::PlannerDaemon::Start(options);
                               });
}
