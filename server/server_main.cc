// glean-server: holds trained models and streams GLean plans over gRPC.
#include <memory>
#include <string>

#include "absl/flags/flag.h"
#include "absl/time/time.h"
#include "base/log.h"
#include "base/parse_flags.h"
#include "rpc/daemon_security.h"
#include "rpc/serving_notice.h"
#include "rpc/stop_signals.h"
#include "server/planner_daemon.h"

ABSL_FLAG(std::string, model_repository, "model_repository",
          "directory of <model>/<version>/model.pb");
ABSL_FLAG(std::string, host, "127.0.0.1",
          "address the gRPC services listen on; beyond loopback it needs TLS and tokens");
ABSL_FLAG(int, port, 50051, "gRPC port (0: any free port)");
ABSL_FLAG(std::string, metrics_address, "127.0.0.1:9464",
          "host:port of the Prometheus /metrics endpoint (port 0: any free port)");
ABSL_FLAG(int, planner_threads, 0, "plans run at once, one thread each (0: the cores)");
ABSL_FLAG(int, threads_per_plan, 1,
          "threads inside one plan, 1 or 2: 2 halves an idle server's latency, 1 gives the most "
          "plans per second under load; plans do not depend on it");
ABSL_FLAG(int, queue_capacity, 64, "plans that may wait for a planner thread");
ABSL_FLAG(absl::Duration, poll_interval, absl::Seconds(10),
          "how often the repository is rescanned for new and removed versions (0: never)");
ABSL_FLAG(absl::Duration, drain_timeout, absl::Seconds(30),
          "on SIGTERM/SIGINT, how long accepted plans may still run");
ABSL_FLAG(int, max_plans_per_caller, -1,
          "plans one caller may have queued or running; -1: with tokens one less than the planner "
          "threads (at least 1), without tokens no limit; 0: no limit");
ABSL_FLAG(absl::Duration, max_plan_time, absl::Minutes(10),
          "the longest one plan may plan (queue time aside); longer ends DEADLINE_EXCEEDED");
ABSL_FLAG(int, max_sessions, 8,
          "Control sessions open at once; one more is refused RESOURCE_EXHAUSTED");
ABSL_FLAG(absl::Duration, control_idle_timeout, absl::Seconds(30),
          "a Control session that sends no message for this long ends DEADLINE_EXCEEDED");
ABSL_FLAG(int, max_iterations, 20000, "the most optimiser iterations a request may ask for");
ABSL_FLAG(int, max_candidates, 1024, "the most candidate plans a request may ask for");
ABSL_FLAG(double, max_rate, 1.0, "the highest plan adaptation rate a request may ask for");
ABSL_FLAG(std::string, admin_token_file, "",
          "file of admin bearer tokens (as --auth_token_file) for glean.v1.PlannerAdmin; without "
          "it admin calls need a loopback caller");
ABSL_FLAG(std::string, port_file, "",
          "once serving, write 'grpc_port=N' and 'metrics_port=N' lines to this file");

int main(int argc, char** argv) {
  glean::ParseFlags(
      argc, argv, "glean-server",
      "glean-server --model_repository DIR [--port 50051] [--metrics_address 127.0.0.1:9464]");
  glean::SetLogProgram("glean-server");

  // Before any thread starts, so that every thread leaves the signals to signals.Wait().
  std::unique_ptr<glean::server::PlannerDaemon> daemon;
  glean::rpc::StopSignals signals([&daemon] {
    glean::LogInfo("SIGHUP, rescanning the repository");
    daemon->Reload();
  });

  glean::server::DaemonOptions options;
  options.model_repository = absl::GetFlag(FLAGS_model_repository);
  options.host = absl::GetFlag(FLAGS_host);
  options.port = absl::GetFlag(FLAGS_port);
  options.metrics_address = absl::GetFlag(FLAGS_metrics_address);
  options.planner_threads = absl::GetFlag(FLAGS_planner_threads);
  options.threads_per_plan = absl::GetFlag(FLAGS_threads_per_plan);
  options.queue_capacity = absl::GetFlag(FLAGS_queue_capacity);
  options.poll_interval = absl::GetFlag(FLAGS_poll_interval);
  options.drain_timeout = absl::GetFlag(FLAGS_drain_timeout);
  options.max_plans_per_caller = absl::GetFlag(FLAGS_max_plans_per_caller);
  options.max_plan_time = absl::GetFlag(FLAGS_max_plan_time);
  options.max_sessions = absl::GetFlag(FLAGS_max_sessions);
  options.control_idle_timeout = absl::GetFlag(FLAGS_control_idle_timeout);
  options.limits.max_iterations = absl::GetFlag(FLAGS_max_iterations);
  options.limits.max_candidates = absl::GetFlag(FLAGS_max_candidates);
  options.limits.max_rate = absl::GetFlag(FLAGS_max_rate);
  options.security = glean::rpc::DaemonSecurityFromFlags();
  options.security.tokens.admin_token_file = absl::GetFlag(FLAGS_admin_token_file);
  options.version = GLEAN_VERSION;

  absl::StatusOr<std::unique_ptr<glean::server::PlannerDaemon>> started =
      glean::server::PlannerDaemon::Start(options);
  if (!started.ok()) {
    glean::LogError(started.status().message());
    return 1;
  }
  daemon = *std::move(started);
  const absl::Status announced = glean::rpc::AnnounceServing(
      {"glean-server", GLEAN_VERSION, options.host, daemon->grpc_port(), options.metrics_address,
       daemon->metrics_port(), absl::GetFlag(FLAGS_port_file)});
  if (!announced.ok()) {
    glean::LogError(announced.message());
    return 1;
  }
  const int signal = signals.Wait();
  glean::LogInfo(glean::rpc::StopSignals::Name(signal));
  daemon->Shutdown();
  return 0;
}
