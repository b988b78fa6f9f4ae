#include "sim/service/sim_daemon.h"

#include <pthread.h>

#include <chrono>
#include <csignal>
#include <cstdio>

#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "base/thread_pool.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"

namespace glean::sim {

SimDaemon::SimDaemon(const SimDaemonOptions& options)
    : options_(options), metrics_(options.version) {}

absl::StatusOr<std::unique_ptr<SimDaemon>> SimDaemon::Start(const SimDaemonOptions& options) {
  if (options.episode_threads < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("episode_threads = ", options.episode_threads, "; need >= 0"));
  }
  if (options.queue_capacity < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("queue_capacity = ", options.queue_capacity, "; need >= 0"));
  }
  if (absl::Status valid = ValidateEpisodeOptions(options.service.demo.episode); !valid.ok()) {
    return valid;
  }
  std::unique_ptr<SimDaemon> d(new SimDaemon(options));
  const int threads =
      options.episode_threads > 0 ? options.episode_threads : ThreadPool::HardwareThreads();
  d->queue_ = std::make_unique<WorkQueue>(threads, options.queue_capacity);
  d->service_ = std::make_unique<SimulatorService>(d->queue_.get(), &d->metrics_, options.service);

  absl::StatusOr<std::unique_ptr<prometheus::Exposer>> exposer =
      StartSimMetricsEndpoint(options.metrics_address, d->metrics_.registry());
  if (!exposer.ok()) return exposer.status();
  d->exposer_ = *std::move(exposer);
  const std::vector<int> ports = d->exposer_->GetListeningPorts();
  d->metrics_port_ = ports.empty() ? 0 : ports.front();

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  const std::string address = absl::StrCat(options.host, ":", options.port);
  builder.AddListeningPort(address, grpc::InsecureServerCredentials(), &d->grpc_port_);
  builder.RegisterService(d->service_.get());
  d->server_ = builder.BuildAndStart();
  if (d->server_ == nullptr || d->grpc_port_ == 0) {
    return absl::UnavailableError(absl::StrCat("port: cannot listen on ", address));
  }
  d->server_->GetHealthCheckService()->SetServingStatus(true);
  return d;
}

SimDaemon::~SimDaemon() { Shutdown(); }

void SimDaemon::Shutdown() {
  absl::MutexLock lock(&shutdown_mu_);
  if (shut_down_ || server_ == nullptr) return;
  shut_down_ = true;
  server_->GetHealthCheckService()->SetServingStatus(false);
  service_->BeginShutdown();
  queue_->StopAccepting();
  if (!queue_->WaitIdle(options_.drain_timeout)) {
    std::fprintf(stderr, "glean-sim: drain timeout; %d episodes still queued or running\n",
                 queue_->queued() + queue_->running());
  }
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  std::fprintf(stderr, "glean-sim: stopped\n");
}

absl::Status RunServe(const SimDaemonOptions& options) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  absl::StatusOr<std::unique_ptr<SimDaemon>> daemon = SimDaemon::Start(options);
  if (!daemon.ok()) return daemon.status();
  const std::string metrics_host =
      options.metrics_address.substr(0, options.metrics_address.rfind(':'));
  std::fprintf(stderr, "glean-sim %s: serving %s:%d, metrics on http://%s:%d/metrics\n",
               options.version.c_str(), options.host.c_str(), (*daemon)->grpc_port(),
               metrics_host.c_str(), (*daemon)->metrics_port());
  if (!options.port_file.empty()) {
    const absl::Status written = WriteFileAtomically(
        options.port_file, absl::StrCat("grpc_port=", (*daemon)->grpc_port(),
                                        "\nmetrics_port=", (*daemon)->metrics_port(), "\n"));
    if (!written.ok())
      return absl::Status(written.code(), absl::StrCat("port_file: ", written.message()));
  }
  int signal = 0;
  while (sigwait(&signals, &signal) != 0) {
  }
  std::fprintf(stderr, "glean-sim: %s\n", signal == SIGTERM ? "SIGTERM" : "SIGINT");
  (*daemon)->Shutdown();
  return absl::OkStatus();
}

}  // namespace glean::sim
