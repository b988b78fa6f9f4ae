#include "rpc/run_daemon.h"

#include <utility>

#include "base/log.h"
#include "rpc/stop_signals.h"

namespace glean::rpc {
namespace {

int Refuse(const absl::Status& status) {
  LogError(status.message());
  return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
}

}  // namespace

int RunDaemon(const std::string& program, const std::string& version,
              const std::function<absl::StatusOr<std::unique_ptr<Daemon>>()>& start) {
  SetLogProgram(program);
  // Before the daemon's threads start, so that every one of them leaves the signals to Wait. A
  // daemon with nothing to reload takes SIGHUP too, whose default action would kill it undrained.
  std::unique_ptr<Daemon> daemon;
  StopSignals signals([&daemon] { daemon->OnReloadSignal(); });
  absl::StatusOr<std::unique_ptr<Daemon>> started = start();
  if (!started.ok()) return Refuse(started.status());
  daemon = *std::move(started);
  if (absl::Status s = daemon->ports().Announce(program, version); !s.ok()) return Refuse(s);
  const int signal = signals.Wait();
  LogInfo(StopSignals::Name(signal));
  daemon->Shutdown();
  return 0;
}

}  // namespace glean::rpc
