// Internal to the client library (not a public header): the status conversion, deadline and
// retry rules every client call shares, and the Trajectory conversion.
#ifndef GLEAN_CLIENT_GRPC_CALL_UTIL_H_
#define GLEAN_CLIENT_GRPC_CALL_UTIL_H_

#include <algorithm>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/planner_client.h"
#include "glean/v1/planner.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/channel_arguments.h"
#include "grpcpp/support/status.h"

namespace glean::client::internal {

inline absl::Status FromGrpc(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

inline void SetDeadline(const ConnectionOptions& options, absl::Duration deadline,
                        grpc::ClientContext* context) {
  const absl::Duration d = deadline > absl::ZeroDuration() ? deadline : options.deadline;
  context->set_deadline(absl::ToChronoTime(absl::Now() + d));
}

// Runs `attempt` until it returns something other than UNAVAILABLE, at most max_attempts times,
// with exponential backoff between attempts.
template <typename T>
absl::StatusOr<T> WithRetry(const ConnectionOptions& options,
                            const std::function<absl::StatusOr<T>()>& attempt) {
  absl::Duration backoff = options.initial_backoff;
  absl::StatusOr<T> result = attempt();
  for (int i = 1;
       i < options.max_attempts && result.status().code() == absl::StatusCode::kUnavailable; ++i) {
    std::this_thread::sleep_for(absl::ToChronoNanoseconds(backoff));
    backoff = std::min(backoff * 2, options.max_backoff);
    result = attempt();
  }
  return result;
}

// The channel every client uses: checked options, large messages (a plan with all candidates),
// round robin over the addresses of a multi-address target. `field` names the address in errors.
inline absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const std::string& target,
                                                                  const ConnectionOptions& options,
                                                                  const char* field) {
  if (target.empty())
    return absl::InvalidArgumentError(absl::StrCat(field, ": the address is empty"));
  if (options.max_attempts < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_attempts = ", options.max_attempts, "; need >= 1"));
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  args.SetLoadBalancingPolicyName("round_robin");
  return grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args);
}

inline Trajectory FromProto(const glean::v1::Trajectory& p) {
  Trajectory t;
  t.steps = p.steps();
  t.names.assign(p.names().begin(), p.names().end());
  t.units.assign(p.units().begin(), p.units().end());
  t.values.assign(p.values().begin(), p.values().end());
  return t;
}

inline void ToProto(const Trajectory& t, glean::v1::Trajectory* p) {
  p->set_steps(t.steps);
  for (const std::string& n : t.names) p->add_names(n);
  for (const std::string& u : t.units) p->add_units(u);
  for (double v : t.values) p->add_values(v);
}

}  // namespace glean::client::internal

#endif  // GLEAN_CLIENT_GRPC_CALL_UTIL_H_
