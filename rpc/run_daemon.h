// The life of a daemon's main, the same for both daemons: the stop signals taken before any
// thread starts, the daemon started and announced, SIGHUP passed on, and a drain on SIGTERM or
// SIGINT.
#ifndef GLEAN_RPC_RUN_DAEMON_H_
#define GLEAN_RPC_RUN_DAEMON_H_

#include <functional>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "rpc/daemon_ports.h"

namespace glean::rpc {

// A started daemon as RunDaemon drives it. Implementations say whether they are thread-safe.
class Daemon {
 public:
  virtual ~Daemon() = default;

  // Its ports, listening.
  virtual const DaemonPorts& ports() const = 0;
  // SIGHUP arrived; runs on main's thread.
  virtual void OnReloadSignal() = 0;
  // Drains and stops serving. Idempotent.
  virtual void Shutdown() = 0;
};

// Names the log after `program` and blocks SIGTERM, SIGINT and SIGHUP for every thread to come
// (rpc/stop_signals.h); then runs `start`, announces the ports (the serving line and the port
// file) and waits, calling OnReloadSignal for each SIGHUP, until SIGTERM or SIGINT, which it logs
// before Shutdown. Call once, from main, before any other thread starts. Returns main's exit
// code: 0 after the stop; when start or the announcement fails, its error is logged and the code
// is 2 for INVALID_ARGUMENT (a flag's value will not do) and 1 otherwise.
int RunDaemon(const std::string& program, const std::string& version,
              const std::function<absl::StatusOr<std::unique_ptr<Daemon>>()>& start);

}  // namespace glean::rpc

#endif  // GLEAN_RPC_RUN_DAEMON_H_
