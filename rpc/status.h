// The one conversion from absl::Status to what a gRPC caller sees, and the metrics label of a
// status code, for both daemons.
#ifndef GLEAN_RPC_STATUS_H_
#define GLEAN_RPC_STATUS_H_

#include <string>

#include "absl/status/status.h"
#include "grpcpp/server_context.h"
#include "grpcpp/support/server_callback.h"
#include "grpcpp/support/status.h"

namespace glean::rpc {

// The status a gRPC caller sees for `status`: the same code and message (absl and gRPC number
// their codes alike).
grpc::Status ToGrpcStatus(const absl::Status& status);

// The metrics and log label of a code: "ok", "cancelled", "invalid_argument", ...
std::string OutcomeLabel(absl::StatusCode code);

// Ends a unary call with `status` through the context's default reactor, which it returns.
grpc::ServerUnaryReactor* FinishUnary(grpc::CallbackServerContext* context,
                                      const absl::Status& status);

}  // namespace glean::rpc

#endif  // GLEAN_RPC_STATUS_H_
