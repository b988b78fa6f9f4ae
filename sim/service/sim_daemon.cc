#include "sim/service/sim_daemon.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/log.h"
#include "base/thread_pool.h"
#include "rpc/drain.h"
#include "rpc/serving_notice.h"
#include "rpc/stop_signals.h"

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
  if (options.max_episodes < 1 || options.max_episodes > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_episodes = ", options.max_episodes, "; need 1..1000"));
  }
  if (options.service.episode_idle_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "episode_idle_timeout = ", absl::FormatDuration(options.service.episode_idle_timeout),
        "; need > 0"));
  }
  if (absl::Status valid = ValidateEpisodeOptions(options.service.demo.episode); !valid.ok()) {
    return valid;
  }
  if (absl::Status s = rpc::CheckExposure(options.host, options.metrics_address, options.security);
      !s.ok()) {
    return s;
  }
  absl::StatusOr<rpc::TokenAuth> auth = rpc::TokenAuth::Load(options.security.tokens);
  if (!auth.ok()) return auth.status();
  std::unique_ptr<SimDaemon> d(new SimDaemon(options));
  d->auth_ = *std::move(auth);
  const int threads =
      options.episode_threads > 0 ? options.episode_threads : ThreadPool::HardwareThreads();
  d->queue_ = std::make_unique<WorkQueue>(threads, options.queue_capacity);
  d->episodes_ = std::make_unique<WorkQueue>(options.max_episodes, /*queue_capacity=*/0);
  d->service_ = std::make_unique<SimulatorService>(d->queue_.get(), d->episodes_.get(),
                                                   &d->metrics_, options.service, &d->auth_);

  absl::StatusOr<std::unique_ptr<rpc::MetricsEndpoint>> metrics_endpoint =
      rpc::MetricsEndpoint::Start(options.metrics_address, d->metrics_.registry(),
                                  options.security.metrics_auth_file);
  if (!metrics_endpoint.ok()) return metrics_endpoint.status();
  d->metrics_endpoint_ = *std::move(metrics_endpoint);
  rpc::GrpcServerOptions grpc_options;
  grpc_options.host = options.host;
  grpc_options.port = options.port;
  grpc_options.tls = options.security.tls;
  grpc_options.health_services = {glean::v1::Simulator::service_full_name()};
  absl::StatusOr<std::unique_ptr<rpc::GrpcServer>> server =
      rpc::GrpcServer::Start(grpc_options, {d->service_.get()});
  if (!server.ok()) return server.status();
  d->server_ = *std::move(server);
  return d;
}

SimDaemon::~SimDaemon() { Shutdown(); }

void SimDaemon::Shutdown() {
  absl::MutexLock lock(&shutdown_mu_);
  if (shut_down_ || server_ == nullptr) return;
  shut_down_ = true;
  // Stepped episodes first: they may run to the drain timeout, then end with UNAVAILABLE.
  const absl::Time drain_end = absl::Now() + options_.drain_timeout;
  service_->BeginShutdown();
  episodes_->StopAccepting();
  if (!episodes_->WaitIdle(options_.drain_timeout)) {
    LogWarning(
        absl::StrCat("drain timeout; ending ", episodes_->running(), " open stepped episodes"));
    service_->EndEpisodes();
    episodes_->WaitIdle(absl::Seconds(5));
  }
  rpc::DrainOptions drain;
  drain.timeout = std::max(absl::ZeroDuration(), drain_end - absl::Now());
  drain.refuse_new_work = [this] { service_->BeginShutdown(); };
  drain.on_timeout = [this] {
    service_->EndEpisodes();
    LogWarning(absl::StrCat("drain timeout; ", queue_->queued() + queue_->running(),
                            " episodes still queued or running"));
  };
  rpc::DrainAndStop(*server_, *queue_, drain);
  LogInfo("stopped");
}

absl::Status RunServe(const SimDaemonOptions& options) {
  SetLogProgram("glean-sim");
  // Before the daemon's threads start, so that they leave the signals to it. glean-sim has
  // nothing to reload, but SIGHUP's default action would kill it without a drain.
  rpc::StopSignals signals([] { LogInfo("SIGHUP: nothing to reload; serving on"); });
  absl::StatusOr<std::unique_ptr<SimDaemon>> daemon = SimDaemon::Start(options);
  if (!daemon.ok()) return daemon.status();
  if (absl::Status announced = rpc::AnnounceServing(
          {"glean-sim", options.version, options.host, (*daemon)->grpc_port(),
           options.metrics_address, (*daemon)->metrics_port(), options.port_file});
      !announced.ok()) {
    return announced;
  }
  const int signal = signals.Wait();
  LogInfo(rpc::StopSignals::Name(signal));
  (*daemon)->Shutdown();
  return absl::OkStatus();
}

}  // namespace glean::sim
