// glean-server: holds trained models and streams GLean plans over gRPC.
#include <pthread.h>

#include <csignal>
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "base/atomic_file.h"
#include "server/planner_daemon.h"

ABSL_FLAG(std::string, model_repository, "model_repository",
          "directory of <model>/<version>/model.pb");
ABSL_FLAG(std::string, host, "0.0.0.0", "address the gRPC services listen on");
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
ABSL_FLAG(int, max_iterations, 20000, "the most optimiser iterations a request may ask for");
ABSL_FLAG(int, max_candidates, 1024, "the most candidate plans a request may ask for");
ABSL_FLAG(double, max_rate, 1.0, "the highest plan adaptation rate a request may ask for");
ABSL_FLAG(std::string, port_file, "",
          "once serving, write 'grpc_port=N' and 'metrics_port=N' lines to this file");

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "glean-server --model_repository DIR [--port 50051] [--metrics_address 127.0.0.1:9464]");
  absl::ParseCommandLine(argc, argv);

  // Signals are taken by sigwait below, so every thread created from here on blocks them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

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
  options.limits.max_iterations = absl::GetFlag(FLAGS_max_iterations);
  options.limits.max_candidates = absl::GetFlag(FLAGS_max_candidates);
  options.limits.max_rate = absl::GetFlag(FLAGS_max_rate);
  options.version = GLEAN_VERSION;

  absl::StatusOr<std::unique_ptr<glean::server::PlannerDaemon>> daemon =
      glean::server::PlannerDaemon::Start(options);
  if (!daemon.ok()) {
    std::fprintf(stderr, "glean-server: %s\n", std::string(daemon.status().message()).c_str());
    return 1;
  }
  const std::string metrics_host =
      options.metrics_address.substr(0, options.metrics_address.rfind(':'));
  std::fprintf(stderr, "glean-server %s: serving %s:%d, metrics on http://%s:%d/metrics\n",
               GLEAN_VERSION, options.host.c_str(), (*daemon)->grpc_port(), metrics_host.c_str(),
               (*daemon)->metrics_port());
  const std::string port_file = absl::GetFlag(FLAGS_port_file);
  if (!port_file.empty()) {
    const absl::Status written = glean::WriteFileAtomically(
        port_file, absl::StrCat("grpc_port=", (*daemon)->grpc_port(),
                                "\nmetrics_port=", (*daemon)->metrics_port(), "\n"));
    if (!written.ok()) {
      std::fprintf(stderr, "glean-server: port_file: %s\n", std::string(written.message()).c_str());
      return 1;
    }
  }
  for (;;) {
    int signal = 0;
    if (sigwait(&signals, &signal) != 0) continue;
    if (signal == SIGHUP) {
      std::fprintf(stderr, "glean-server: SIGHUP, rescanning the repository\n");
      (*daemon)->Reload();
      continue;
    }
    std::fprintf(stderr, "glean-server: %s\n", signal == SIGTERM ? "SIGTERM" : "SIGINT");
    (*daemon)->Shutdown();
    return 0;
  }
}
