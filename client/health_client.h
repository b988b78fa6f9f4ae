// grpc.health.v1 checks of a glean daemon (glean-server or glean-sim), for the `glean health`
// command, container health checks and operators. No gRPC or protobuf types appear here.
#ifndef GLEAN_CLIENT_HEALTH_CLIENT_H_
#define GLEAN_CLIENT_HEALTH_CLIENT_H_

#include <string>

#include "absl/status/statusor.h"
#include "client/planner_client.h"

namespace glean::client {

// The grpc.health.v1 serving statuses.
enum class ServingStatus { kUnknown, kServing, kNotServing, kServiceUnknown };

// "UNKNOWN", "SERVING", "NOT_SERVING", "SERVICE_UNKNOWN", as grpc.health.v1 spells them.
const char* ServingStatusName(ServingStatus status);

// One Health/Check call to `target` for `service` (empty: the daemon as a whole), within
// options.deadline, with the options' TLS and token, retried on UNAVAILABLE up to
// options.max_attempts. The call's error as it came: NOT_FOUND for a service the daemon does not
// know, UNAVAILABLE when nothing answers.
absl::StatusOr<ServingStatus> CheckHealth(const std::string& target, const std::string& service,
                                          const ConnectionOptions& options);

}  // namespace glean::client

#endif  // GLEAN_CLIENT_HEALTH_CLIENT_H_
