#include "server/planner_daemon.h"

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/log.h"
#include "base/quote.h"
#include "base/status_macros.h"
#include "base/thread_pool.h"
#include "rpc/drain.h"

namespace glean::server {
namespace {

// How often glean-server looks for freed heap memory to give back, and how much it lets lie.
constexpr absl::Duration kTrimInterval = absl::Seconds(1);
constexpr size_t kTrimThresholdBytes = size_t{16} << 20;

int MaxPlansPerCaller(const DaemonOptions& options, int planner_threads, bool tokens) {
  if (options.max_plans_per_caller >= 0) return options.max_plans_per_caller;
  return tokens ? std::max(1, planner_threads - 1) : 0;
}

}  // namespace

PlannerDaemon::PlannerDaemon(const DaemonOptions& options)
    : options_(options), metrics_(options.version), repository_(options.model_repository) {}

absl::StatusOr<std::unique_ptr<PlannerDaemon>> PlannerDaemon::Start(const DaemonOptions& options) {
  if (options.queue_capacity < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("queue_capacity = ", options.queue_capacity, "; need >= 0"));
  }
  if (options.threads_per_plan < 1 || options.threads_per_plan > 2) {
    return absl::InvalidArgumentError(absl::StrCat("threads_per_plan = ", options.threads_per_plan,
                                                   "; need 1 or 2 (a plan has 2 shards)"));
  }
  if (options.planner_threads < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("planner_threads = ", options.planner_threads, "; need >= 0"));
  }
  if (options.max_plan_time <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_plan_time = ", absl::FormatDuration(options.max_plan_time), "; need > 0"));
  }
  if (options.max_plans_per_caller < -1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_plans_per_caller = ", options.max_plans_per_caller, "; need >= -1 (-1: automatic)"));
  }
  if (options.max_sessions < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_sessions = ", options.max_sessions, "; need >= 1"));
  }
  if (options.control_idle_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat("control_idle_timeout = ", absl::FormatDuration(options.control_idle_timeout),
                     "; need > 0"));
  }
  // A mistyped path would otherwise serve no models, and say nothing.
  std::error_code ec;
  if (!std::filesystem::is_directory(options.model_repository, ec)) {
    return absl::NotFoundError(absl::StrCat("model_repository = ", Quote(options.model_repository),
                                            ": no such directory"));
  }
  rpc::DaemonPortsOptions ports = options.ports;
  ports.max_receive_message_bytes = kMaxRequestBytes;
  GLEAN_ASSIGN_OR_RETURN(std::unique_ptr<rpc::DaemonPorts> opened, rpc::DaemonPorts::Open(ports));
  std::unique_ptr<PlannerDaemon> d(new PlannerDaemon(options));
  d->ports_ = std::move(opened);
  const rpc::TokenAuth* auth = d->ports_->auth();
  d->OnScan(d->repository_.Scan());
  if (d->repository_.loaded_models() == 0) {
    LogWarning(absl::StrCat("the model repository ", Quote(options.model_repository),
                            " holds no loadable model yet; serving none"));
  }

  const int threads =
      options.planner_threads > 0 ? options.planner_threads : ThreadPool::HardwareThreads();
  d->scheduler_ = std::make_unique<WorkQueue>(threads, options.queue_capacity);
  ControlOptions control;
  control.max_sessions = options.max_sessions;
  control.idle_timeout = options.control_idle_timeout;
  control.limits = options.limits;
  control.first_plan_threads = threads;
  d->control_ = std::make_unique<ControlSessions>(&d->repository_, &d->metrics_, control);
  PlannerServiceOptions service;
  service.limits = options.limits;
  service.threads_per_plan = options.threads_per_plan;
  service.max_plan_time = options.max_plan_time;
  service.max_plans_per_caller = MaxPlansPerCaller(options, threads, auth->enabled());
  d->planner_ = std::make_unique<PlannerService>(&d->repository_, d->scheduler_.get(),
                                                 d->control_.get(), &d->metrics_, service, auth);
  PlannerDaemon* raw = d.get();
  d->admin_ = std::make_unique<AdminService>(
      &d->repository_, [raw](const ScanReport& report) { raw->OnScan(report); }, auth);
  GLEAN_RETURN_IF_ERROR(d->ports_->Listen(
      d->metrics_.shared_registry(), {d->planner_.get(), d->admin_.get()},
      {glean::v1::Planner::service_full_name(), glean::v1::PlannerAdmin::service_full_name()}));
  d->trimmer_ = std::make_unique<MemoryTrimmer>(kTrimInterval, kTrimThresholdBytes);
  if (options.poll_interval > absl::ZeroDuration()) {
    d->poll_thread_ = std::thread([raw] { raw->PollLoop(); });
  }
  return d;
}

PlannerDaemon::~PlannerDaemon() {
  Shutdown();
  stop_polling_.Notify();
  if (poll_thread_.joinable()) poll_thread_.join();
}

void PlannerDaemon::OnScan(const ScanReport& report) {
  for (const std::string& s : report.loaded) LogInfo(absl::StrCat("model loaded: ", s));
  for (const std::string& s : report.removed) LogInfo(absl::StrCat("model removed: ", s));
  for (const std::string& s : report.failed) LogWarning(absl::StrCat("model load failed: ", s));
  metrics_.AddModelLoadFailures(static_cast<int>(report.failed.size()));
  metrics_.SetModelsLoaded(repository_.loaded_models());
}

void PlannerDaemon::Reload() { OnScan(repository_.Scan()); }

void PlannerDaemon::OnReloadSignal() {
  LogInfo("SIGHUP, rescanning the repository");
  Reload();
}

void PlannerDaemon::PollLoop() {
  while (!stop_polling_.WaitForNotificationWithTimeout(options_.poll_interval)) Reload();
}

void PlannerDaemon::Shutdown() {
  absl::MutexLock lock(&shutdown_mu_);
  if (shut_down_ || ports_ == nullptr || !ports_->listening()) return;
  shut_down_ = true;
  LogInfo(absl::StrCat("shutting down, ", planner_->in_flight(), " plans in flight, ",
                       control_->open(), " control sessions"));
  rpc::DrainOptions drain;
  drain.timeout = options_.drain_timeout;
  // Sessions end after their step in flight (they do not wait for plans); plans run meanwhile.
  drain.refuse_new_work = [this] {
    planner_->BeginShutdown();
    if (!control_->Drain(options_.drain_timeout)) {
      LogWarning("drain timeout; stopped the control steps");
    }
  };
  drain.on_timeout = [this] {
    LogWarning(absl::StrCat("drain timeout; stopping ", planner_->in_flight(), " plans"));
    planner_->StopAll();
    // Plans stop within one iteration.
    scheduler_->WaitIdle(absl::Seconds(30));
  };
  rpc::DrainAndStop(ports_->server(), *scheduler_, drain);
  LogInfo("stopped");
}

}  // namespace glean::server
