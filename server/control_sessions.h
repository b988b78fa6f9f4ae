// The Control RPC's sessions on glean-server: how many may be open, the threads their plans run
// on, the idle watch, and the drain on shutdown.
#ifndef GLEAN_SERVER_CONTROL_SESSIONS_H_
#define GLEAN_SERVER_CONTROL_SESSIONS_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "base/work_queue.h"
#include "glean/v1/planner.grpc.pb.h"
#include "server/control_call.h"
#include "server/model_repository.h"
#include "server/server_metrics.h"

namespace glean::server {

struct ControlOptions {
  int max_sessions = 8;
  absl::Duration idle_timeout = absl::Seconds(30);
  models::PlanLimits limits;
  int first_plan_threads = 1;  // a session's first plan's threads (the daemon: its planner threads)
};

// Every open session. A session computes on a step thread of its own (as many threads as
// sessions, so a session never waits for another's step, nor for a queued Plan). It has one job
// at a time, but its next job may be queued while the one that sent the reply returns, so the
// step queue holds one waiting job per session and never refuses one. Thread-safe. Owned by the
// daemon; the repository and metrics must outlive it, and it must outlive the gRPC server.
class ControlSessions {
 public:
  ControlSessions(ModelRepository* repository, ServerMetrics* metrics,
                  const ControlOptions& options);
  ~ControlSessions();
  ControlSessions(const ControlSessions&) = delete;
  ControlSessions& operator=(const ControlSessions&) = delete;

  // The reactor of a new Control RPC: a session, or a refusal (RESOURCE_EXHAUSTED naming
  // --max_sessions when full, UNAVAILABLE once draining).
  grpc::ServerBidiReactor<glean::v1::ControlRequest, glean::v1::ControlResponse>* Open(
      grpc::CallbackServerContext* context) ABSL_LOCKS_EXCLUDED(mu_);

  // Refuses new sessions; ends waiting sessions at once and computing ones after their step,
  // UNAVAILABLE; waits up to `timeout` for every session to close, then stops the steps still
  // running and waits for them (they stop within one iteration). Returns whether every session
  // closed within the timeout.
  bool Drain(absl::Duration timeout) ABSL_LOCKS_EXCLUDED(mu_);

  int open() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  void Closed(const std::string& id) ABSL_LOCKS_EXCLUDED(mu_);
  void WatchIdle();
  // Every live session; the shared_ptrs are released by the caller outside mu_.
  std::vector<std::shared_ptr<ControlCall>> Live() ABSL_LOCKS_EXCLUDED(mu_);
  bool WaitClosed(absl::Duration timeout) ABSL_LOCKS_EXCLUDED(mu_);

  ServerMetrics* const metrics_;
  const ControlOptions options_;
  ControlEnv env_;

  mutable absl::Mutex mu_;
  std::map<std::string, std::weak_ptr<ControlCall>> calls_ ABSL_GUARDED_BY(mu_);
  bool draining_ ABSL_GUARDED_BY(mu_) = false;

  absl::Notification stop_watching_;
  std::thread watcher_;
  // Last: destroyed first, so the jobs it still runs release their sessions while mu_ exists.
  WorkQueue steps_;
};

}  // namespace glean::server

#endif  // GLEAN_SERVER_CONTROL_SESSIONS_H_
