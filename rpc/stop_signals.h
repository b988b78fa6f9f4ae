// The signals a daemon's main waits for: SIGTERM and SIGINT stop it, SIGHUP (where the daemon
// has a reload) reloads it.
#ifndef GLEAN_RPC_STOP_SIGNALS_H_
#define GLEAN_RPC_STOP_SIGNALS_H_

#include <csignal>
#include <functional>

namespace glean::rpc {

// Takes SIGTERM, SIGINT and, when there is a reload, SIGHUP out of normal delivery so that one
// thread can wait for them with sigwait. Construct it in main before any other thread starts:
// threads inherit the blocked set, so the signals reach the waiting thread only. Owned by main;
// Wait is for that one thread. The signals stay blocked after it is destroyed.
class StopSignals {
 public:
  // `on_reload` runs on the waiting thread for each SIGHUP; empty: SIGHUP keeps its default action.
  explicit StopSignals(std::function<void()> on_reload = nullptr);
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // Blocks until SIGTERM or SIGINT arrives and returns it; runs on_reload for each SIGHUP
  // meanwhile.
  int Wait();

  // "SIGTERM", "SIGINT" or "SIGHUP".
  static const char* Name(int signal);

 private:
  const std::function<void()> on_reload_;
  sigset_t signals_;
};

}  // namespace glean::rpc

#endif  // GLEAN_RPC_STOP_SIGNALS_H_
