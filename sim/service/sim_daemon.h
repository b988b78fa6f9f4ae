// glean-sim serve wired together: the episode threads, the Simulator service with health and
// reflection, and the metrics endpoint; and the signal loop that runs it.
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
#include "rpc/auth.h"
#include "rpc/daemon_security.h"
#include "rpc/grpc_server.h"
#include "rpc/metrics.h"
#include "sim/service/sim_metrics.h"
#include "sim/service/simulator_service.h"

namespace glean::sim {

struct SimDaemonOptions {
  std::string host = "127.0.0.1";
  int port = 50052;                                // 0: any free port
  std::string metrics_address = "127.0.0.1:9465";  // port 0: any free port
  int episode_threads = 0;                         // 0: the hardware threads
  int queue_capacity = 256;
  int max_episodes = 16;  // stepped episodes open at once, each on its own thread
  absl::Duration drain_timeout = absl::Seconds(20);
  SimServiceOptions service;
  rpc::DaemonSecurity security;  // beyond loopback: TLS and tokens, or insecure
  std::string version;
  std::string port_file;  // once serving: "grpc_port=N" and "metrics_port=N" lines
};

// The running daemon. Thread-safe: Shutdown may be called from any thread.
class SimDaemon {
 public:
  static absl::StatusOr<std::unique_ptr<SimDaemon>> Start(const SimDaemonOptions& options);
  ~SimDaemon();

  int grpc_port() const { return server_->port(); }
  int metrics_port() const { return metrics_endpoint_->port(); }

  // Health turns NOT_SERVING, new requests get UNAVAILABLE, queued and open episodes run for up
  // to the drain timeout (open stepped episodes then end with UNAVAILABLE); then the server
  // stops. Idempotent.
  void Shutdown();

 private:
  explicit SimDaemon(const SimDaemonOptions& options);

  const SimDaemonOptions options_;
  rpc::TokenAuth auth_;
  SimMetrics metrics_;
  std::unique_ptr<WorkQueue> queue_;
  std::unique_ptr<WorkQueue> episodes_;
  std::unique_ptr<SimulatorService> service_;
  std::unique_ptr<rpc::MetricsEndpoint> metrics_endpoint_;
  std::unique_ptr<rpc::GrpcServer> server_;
  absl::Mutex shutdown_mu_;
  bool shut_down_ ABSL_GUARDED_BY(shutdown_mu_) = false;
};

// `glean-sim serve`: starts the daemon and waits for SIGTERM or SIGINT, then drains. OK on a clean
// stop. Blocks the signals in every thread it creates.
absl::Status RunServe(const SimDaemonOptions& options);

}  // namespace glean::sim

#endif  // GLEAN_SIM_SERVICE_SIM_DAEMON_H_
