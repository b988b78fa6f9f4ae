// glean-server wired together: the model repository and its poll, the planner threads, the gRPC
// services (Planner, PlannerAdmin, health, reflection) and the metrics endpoint.
#ifndef GLEAN_SERVER_PLANNER_DAEMON_H_
#define GLEAN_SERVER_PLANNER_DAEMON_H_

#include <memory>
#include <string>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "base/work_queue.h"
#include "rpc/daemon_ports.h"
#include "rpc/run_daemon.h"
#include "server/admin_service.h"
#include "server/control_sessions.h"
#include "server/memory_trimmer.h"
#include "server/model_repository.h"
#include "server/planner_proto.h"
#include "server/planner_service.h"
#include "server/server_metrics.h"

namespace glean::server {

struct DaemonOptions {
  std::string model_repository = "model_repository";
  // host, gRPC port, metrics address; TLS and tokens (admin tokens too), the port file.
  rpc::DaemonPortsOptions ports = rpc::LoopbackPorts(50051, "127.0.0.1:9464");
  int planner_threads = 0;   // plans at once; 0: the hardware threads
  int threads_per_plan = 1;  // threads inside one plan (its candidates are split in two shards)
  int queue_capacity = 64;
  absl::Duration poll_interval = absl::Seconds(10);  // 0: no polling
  absl::Duration drain_timeout = absl::Seconds(30);
  int max_sessions = 8;  // Control sessions open at once
  absl::Duration control_idle_timeout = absl::Seconds(30);
  models::PlanLimits limits;
  // Plans one caller may have queued or running; -1: with tokens, one less than the planner
  // threads (at least 1), so no caller holds them all; without tokens, no limit. 0: no limit.
  int max_plans_per_caller = -1;
  absl::Duration max_plan_time = absl::Minutes(10);  // one plan's planning; longer is stopped
  std::string version;
};

// The running daemon. Start returns once every service answers; Shutdown drains and stops.
// Thread-safe: Reload and Shutdown may be called from any thread (a signal-waiting main).
class PlannerDaemon final : public rpc::Daemon {
 public:
  static absl::StatusOr<std::unique_ptr<PlannerDaemon>> Start(const DaemonOptions& options);
  ~PlannerDaemon() override;

  const rpc::DaemonPorts& ports() const override { return *ports_; }

  // Rescans the repository now (and on each poll).
  void Reload();
  // SIGHUP: logs it and rescans.
  void OnReloadSignal() override;
  // Health turns NOT_SERVING and new plans and sessions get UNAVAILABLE; open Control sessions
  // end after their step in flight; accepted plans run until `drain_timeout`, then are stopped;
  // then the server stops. Idempotent.
  void Shutdown() override;

 private:
  explicit PlannerDaemon(const DaemonOptions& options);
  void OnScan(const ScanReport& report);
  void PollLoop();

  const DaemonOptions options_;
  ServerMetrics metrics_;
  ModelRepository repository_;
  std::unique_ptr<WorkQueue> scheduler_;
  std::unique_ptr<ControlSessions> control_;
  std::unique_ptr<PlannerService> planner_;
  std::unique_ptr<AdminService> admin_;
  std::unique_ptr<rpc::DaemonPorts> ports_;  // after the services: the server stops first
  std::unique_ptr<MemoryTrimmer> trimmer_;
  absl::Notification stop_polling_;
  std::thread poll_thread_;
  absl::Mutex shutdown_mu_;
  bool shut_down_ ABSL_GUARDED_BY(shutdown_mu_) = false;
};

}  // namespace glean::server

#endif  // GLEAN_SERVER_PLANNER_DAEMON_H_
