#include "rpc/drain.h"

#include "absl/time/clock.h"

namespace glean::rpc {

bool DrainAndStop(GrpcServer& server, WorkQueue& work, const DrainOptions& options) {
  server.SetNotServing();
  if (options.refuse_new_work) options.refuse_new_work();
  const absl::Time refusing_since = absl::Now();
  work.StopAccepting();
  const bool drained = work.WaitIdle(options.timeout);
  if (!drained && options.on_timeout) options.on_timeout();
  absl::SleepFor(refusing_since + options.lame_duck - absl::Now());
  // Every stream has finished; what is left are idle connections, which would otherwise hold
  // Shutdown until its deadline.
  server.Shutdown(absl::Seconds(1));
  return drained;
}

}  // namespace glean::rpc
