#include "sim/service/sim_daemon.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/log.h"
#include "base/status_macros.h"
#include "base/thread_pool.h"
#include "rpc/drain.h"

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
  GLEAN_ASSIGN_OR_RETURN(std::unique_ptr<rpc::DaemonPorts> ports,
                         rpc::DaemonPorts::Open(options.ports));
  std::unique_ptr<SimDaemon> d(new SimDaemon(options));
  d->ports_ = std::move(ports);
  const int threads =
      options.episode_threads > 0 ? options.episode_threads : ThreadPool::HardwareThreads();
  d->queue_ = std::make_unique<WorkQueue>(threads, options.queue_capacity);
  d->episodes_ = std::make_unique<WorkQueue>(options.max_episodes, /*queue_capacity=*/0);
  d->service_ = std::make_unique<SimulatorService>(
      d->queue_.get(), d->episodes_.get(), &d->metrics_, options.service, d->ports_->auth());
  GLEAN_RETURN_IF_ERROR(d->ports_->Listen(d->metrics_.registry(), {d->service_.get()},
                                          {glean::v1::Simulator::service_full_name()}));
  return d;
}

SimDaemon::~SimDaemon() { Shutdown(); }

void SimDaemon::OnReloadSignal() { LogInfo("SIGHUP: nothing to reload; serving on"); }

void SimDaemon::Shutdown() {
  absl::MutexLock lock(&shutdown_mu_);
  if (shut_down_ || ports_ == nullptr || !ports_->listening()) return;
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
  rpc::DrainAndStop(ports_->server(), *queue_, drain);
  LogInfo("stopped");
}

}  // namespace glean::sim
