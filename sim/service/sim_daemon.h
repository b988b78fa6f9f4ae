// glean-sim serve wired together: the episode threads, the Simulator service with health and
// reflection, and the metrics endpoint. rpc::RunDaemon runs it.
#ifndef GLEAN_SIM_SERVICE_SIM_DAEMON_H_
#define GLEAN_SIM_SERVICE_SIM_DAEMON_H_

#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "base/work_queue.h"
#include "rpc/daemon_ports.h"
#include "rpc/run_daemon.h"
#include "sim/service/sim_metrics.h"
#include "sim/service/simulator_service.h"

namespace glean::sim {

struct SimDaemonOptions {
  // host, gRPC port, metrics address; TLS and tokens, the port file.
  rpc::DaemonPortsOptions ports = rpc::LoopbackPorts(50052, "127.0.0.1:9465");
  int episode_threads = 0;  // 0: the hardware threads
  int queue_capacity = 256;
  int max_episodes = 16;  // stepped episodes open at once, each on its own thread
  absl::Duration drain_timeout = absl::Seconds(20);
  SimServiceOptions service;
  std::string version;
};

// The running daemon. Thread-safe: Shutdown may be called from any thread.
class SimDaemon final : public rpc::Daemon {
 public:
  static absl::StatusOr<std::unique_ptr<SimDaemon>> Start(const SimDaemonOptions& options);
  ~SimDaemon() override;

  const rpc::DaemonPorts& ports() const override { return *ports_; }

  // SIGHUP: glean-sim has nothing to reload; logs that it serves on.
  void OnReloadSignal() override;
  // Health turns NOT_SERVING, new requests get UNAVAILABLE, queued and open episodes run for up
  // to the drain timeout (open stepped episodes then end with UNAVAILABLE); then the server
  // stops. Idempotent.
  void Shutdown() override;

 private:
  explicit SimDaemon(const SimDaemonOptions& options);

  const SimDaemonOptions options_;
  SimMetrics metrics_;
  std::unique_ptr<WorkQueue> queue_;
  std::unique_ptr<WorkQueue> episodes_;
  std::unique_ptr<SimulatorService> service_;
  std::unique_ptr<rpc::DaemonPorts> ports_;  // after the service: the server stops first
  absl::Mutex shutdown_mu_;
  bool shut_down_ ABSL_GUARDED_BY(shutdown_mu_) = false;
};

}  // namespace glean::sim

#endif  // GLEAN_SIM_SERVICE_SIM_DAEMON_H_
