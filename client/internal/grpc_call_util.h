// Internal to the client library (not a public header): the channel, the status conversion,
// deadline, token and retry rules every client call shares, and the Trajectory conversion.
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

// Every call's context: its deadline (`deadline`, or the connection's when 0) and the bearer
// token as "authorization" metadata (sent per call, so plaintext loopback channels carry it too).
inline void PrepareContext(const ConnectionOptions& options, absl::Duration deadline,
                           grpc::ClientContext* context) {
  const absl::Duration d = deadline > absl::ZeroDuration() ? deadline : options.deadline;
  context->set_deadline(absl::ToChronoTime(absl::Now() + d));
  if (!options.token.empty()) context->AddMetadata("authorization", "Bearer " + options.token);
}

// Runs a stream start `attempt` once, or, with retry_plan_streams, until it returns something
// other than UNAVAILABLE, at most max_attempts times with exponential backoff. Unary calls are
// retried by the channel's retry policy instead (ServiceConfigJson).
template <typename T>
absl::StatusOr<T> WithStreamRetry(const ConnectionOptions& options,
                                  const std::function<absl::StatusOr<T>()>& attempt) {
  absl::StatusOr<T> result = attempt();
  if (!options.retry_plan_streams) return result;
  absl::Duration backoff = options.initial_backoff;
  for (int i = 1;
       i < options.max_attempts && result.status().code() == absl::StatusCode::kUnavailable; ++i) {
    std::this_thread::sleep_for(absl::ToChronoNanoseconds(backoff));
    backoff = std::min(backoff * 2, options.max_backoff);
    result = attempt();
  }
  return result;
}

// The service config of every channel: round robin, and a retry policy (max_attempts, capped at
// gRPC's 5; the backoffs; UNAVAILABLE only) for the unary methods. No policy for 1 attempt.
std::string ServiceConfigJson(const ConnectionOptions& options);

// Plaintext credentials without tls.ca_file; else TLS, mutual with cert_file and key_file.
// NOT_FOUND naming the field and path of a file it cannot read.
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> MakeCredentials(const TlsOptions& tls);

// The channel every client uses (channel.cc): checked options, TLS, large messages (a plan with
// all candidates), the service config. `field` names the address in errors.
absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const std::string& target,
                                                           const ConnectionOptions& options,
                                                           const char* field);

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

  // One unary call with the connection's deadline and token (the channel retries it on
  // UNAVAILABLE): `call` runs the RPC into `response`, `convert` turns it into the result.
  template <typename Response, typename Result>
  absl::StatusOr<Result> Unary(
      const std::function<grpc::Status(grpc::ClientContext*, Response*)>& call,
      const std::function<Result(const Response&)>& convert) const {
    grpc::ClientContext context;
    PrepareContext(options, absl::ZeroDuration(), &context);
    Response response;
    grpc::Status status = call(&context, &response);
    if (!status.ok()) return FromGrpc(status);
    return convert(response);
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
