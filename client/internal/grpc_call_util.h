// Internal to the client library (not a public header): the status conversion, deadline and
// retry rules every client call shares, and the Trajectory conversion.
#ifndef GLEAN_CLIENT_INTERNAL_GRPC_CALL_UTIL_H_
#define GLEAN_CLIENT_INTERNAL_GRPC_CALL_UTIL_H_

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
#include "grpcpp/support/sync_stream.h"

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

// What a client class holds for one service: its options, channel and stub. Owned by the client
// object; thread-safe, as gRPC stubs are.
template <typename Service>
struct Connection {
  ConnectionOptions options;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<typename Service::Stub> stub;

  // Opens the channel to `target`; `field` names the address in errors.
  absl::Status Open(const std::string& target, const ConnectionOptions& connection_options,
                    const char* field) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> made =
        MakeChannel(target, connection_options, field);
    if (!made.ok()) return made.status();
    options = connection_options;
    channel = *std::move(made);
    stub = Service::NewStub(channel);
    return absl::OkStatus();
  }

  // One unary call with the connection's deadline, retried on UNAVAILABLE: `call` runs the RPC
  // into a fresh response, `convert` turns the response into the result.
  template <typename Response, typename Result>
  absl::StatusOr<Result> Unary(
      const std::function<grpc::Status(grpc::ClientContext*, Response*)>& call,
      const std::function<Result(const Response&)>& convert) const {
    return WithRetry<Result>(options, [&]() -> absl::StatusOr<Result> {
      grpc::ClientContext context;
      SetDeadline(options, absl::ZeroDuration(), &context);
      Response response;
      grpc::Status status = call(&context, &response);
      if (!status.ok()) return FromGrpc(status);
      return convert(response);
    });
  }
};

// Reads a server stream to its end, handing each event to `on_event`; once it returns false the
// call is cancelled, the events still in flight are dropped, and the result is CANCELLED with
// `stopped_message`.
template <typename Event>
absl::Status ReadStream(grpc::ClientContext* context, grpc::ClientReader<Event>* reader,
                        const std::function<bool(const Event&)>& on_event,
                        const char* stopped_message) {
  Event event;
  bool stopped = false;
  while (reader->Read(&event)) {
    if (stopped) continue;
    if (!on_event(event)) {
      stopped = true;
      context->TryCancel();
    }
  }
  grpc::Status status = reader->Finish();
  if (stopped) return absl::CancelledError(stopped_message);
  return FromGrpc(status);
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

#endif  // GLEAN_CLIENT_INTERNAL_GRPC_CALL_UTIL_H_
