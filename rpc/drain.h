// How a daemon stops serving: the order both daemons follow on SIGTERM and SIGINT.
#ifndef GLEAN_RPC_DRAIN_H_
#define GLEAN_RPC_DRAIN_H_

#include <functional>

#include "absl/time/time.h"
#include "base/work_queue.h"
#include "rpc/grpc_server.h"

namespace glean::rpc {

struct DrainOptions {
  // How long accepted work may still run.
  absl::Duration timeout = absl::Seconds(30);
  // Tells the services to answer UNAVAILABLE from now on. May be empty.
  std::function<void()> refuse_new_work;
  // Called when work is left at the timeout, before the server stops: the daemon stops it, or
  // says what it leaves. May be empty.
  std::function<void()> on_timeout;
  // The least time from refuse_new_work to the server's Shutdown, in which new calls still reach
  // the services and get their UNAVAILABLE (and their log line). gRPC's Shutdown ends a call it
  // finds not yet taken by a reactor CANCELLED, which a client does not retry; clients sending
  // back to back learn of the drain from the refusals before that.
  absl::Duration lame_duck = absl::Seconds(1);
};

// Health NOT_SERVING, then refuse_new_work, then `work` stops accepting and runs what it holds for
// up to the timeout (on_timeout if that is not enough); once the lame duck time has passed too,
// `server` stops listening, waits a second for open calls (by now idle connections) and cancels
// them. Returns whether the work finished within the timeout. Call once, from the thread that
// stops the daemon.
bool DrainAndStop(GrpcServer& server, WorkQueue& work, const DrainOptions& options);

}  // namespace glean::rpc

#endif  // GLEAN_RPC_DRAIN_H_
