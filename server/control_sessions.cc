#include "server/control_sessions.h"

#include <algorithm>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "rpc/status.h"
#include "server/call_util.h"

namespace glean::server {

ControlSessions::ControlSessions(ModelRepository* repository, ServerMetrics* metrics,
                                 const ControlOptions& options)
    : metrics_(metrics),
      options_(options),
      steps_(std::max(1, options.max_sessions), std::max(1, options.max_sessions)) {
  env_.repository = repository;
  env_.metrics = metrics;
  env_.steps = &steps_;
  env_.limits = options.limits;
  env_.idle_timeout = options.idle_timeout;
  env_.first_plan_threads = options.first_plan_threads;
  watcher_ = std::thread([this] { WatchIdle(); });
}

ControlSessions::~ControlSessions() {
  stop_watching_.Notify();
  watcher_.join();
}

grpc::ServerBidiReactor<glean::v1::ControlRequest, glean::v1::ControlResponse>*
ControlSessions::Open(grpc::CallbackServerContext* context) {
  absl::Status refused;
  std::shared_ptr<ControlCall> call;
  {
    absl::MutexLock lock(&mu_);
    if (draining_) {
      refused = absl::UnavailableError("glean-server is shutting down");
    } else if (static_cast<int>(calls_.size()) >= options_.max_sessions) {
      refused = absl::ResourceExhaustedError(
          absl::StrCat("the server holds --max_sessions = ", options_.max_sessions,
                       " open control sessions; retry when one has ended"));
    } else {
      const std::string id = RandomId();
      call =
          std::make_shared<ControlCall>(id, env_, DeadlineOf(*context), [this, id] { Closed(id); });
      calls_[id] = call;
      metrics_->SetControlSessions(static_cast<int>(calls_.size()));
    }
  }
  if (!refused.ok()) {
    metrics_->ControlSessionEnded("rejected");
    return ControlReactor::Rejected(rpc::ToGrpcStatus(refused));
  }
  return new ControlReactor(std::move(call), context);
}

void ControlSessions::Closed(const std::string& id) {
  absl::MutexLock lock(&mu_);
  calls_.erase(id);
  metrics_->SetControlSessions(static_cast<int>(calls_.size()));
}

int ControlSessions::open() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(calls_.size());
}

std::vector<std::shared_ptr<ControlCall>> ControlSessions::Live() {
  std::vector<std::shared_ptr<ControlCall>> live;
  absl::MutexLock lock(&mu_);
  for (auto& [id, weak] : calls_) {
    if (std::shared_ptr<ControlCall> call = weak.lock()) live.push_back(std::move(call));
  }
  return live;
}

void ControlSessions::WatchIdle() {
  // A tenth of the timeout (at most 100 ms) between looks: a session ends at most that late.
  const absl::Duration tick = std::min(absl::Milliseconds(100),
                                       std::max(absl::Milliseconds(1), options_.idle_timeout / 10));
  while (!stop_watching_.WaitForNotificationWithTimeout(tick)) {
    const absl::Time now = absl::Now();
    for (const std::shared_ptr<ControlCall>& call : Live()) call->CheckIdle(now);
  }
}

bool ControlSessions::WaitClosed(absl::Duration timeout) {
  auto none_open = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return calls_.empty(); };
  absl::MutexLock lock(&mu_);
  return mu_.AwaitWithTimeout(absl::Condition(&none_open), timeout);
}

bool ControlSessions::Drain(absl::Duration timeout) {
  {
    absl::MutexLock lock(&mu_);
    draining_ = true;
  }
  for (const std::shared_ptr<ControlCall>& call : Live()) call->Drain();
  if (WaitClosed(timeout)) return true;
  for (const std::shared_ptr<ControlCall>& call : Live()) call->Stop();
  WaitClosed(absl::Seconds(30));
  return false;
}

}  // namespace glean::server
