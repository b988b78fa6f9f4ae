#include "client/health_client.h"

#include "client/internal/grpc_call_util.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace glean::client {
namespace {

namespace health = grpc::health::v1;

ServingStatus FromProto(health::HealthCheckResponse::ServingStatus status) {
  switch (status) {
    case health::HealthCheckResponse::SERVING:
      return ServingStatus::kServing;
    case health::HealthCheckResponse::NOT_SERVING:
      return ServingStatus::kNotServing;
    case health::HealthCheckResponse::SERVICE_UNKNOWN:
      return ServingStatus::kServiceUnknown;
    default:
      return ServingStatus::kUnknown;
  }
}

}  // namespace

const char* ServingStatusName(ServingStatus status) {
  switch (status) {
    case ServingStatus::kServing:
      return "SERVING";
    case ServingStatus::kNotServing:
      return "NOT_SERVING";
    case ServingStatus::kServiceUnknown:
      return "SERVICE_UNKNOWN";
    case ServingStatus::kUnknown:
      break;
  }
  return "UNKNOWN";
}

absl::StatusOr<ServingStatus> CheckHealth(const std::string& target, const std::string& service,
                                          const ConnectionOptions& options) {
  internal::Connection<health::Health> connection;
  if (absl::Status s = connection.Open(target, options, "target"); !s.ok()) return s;
  health::HealthCheckRequest request;
  request.set_service(service);
  return connection.Unary<health::HealthCheckResponse, ServingStatus>(
      [&](grpc::ClientContext* context, health::HealthCheckResponse* response) {
        return connection.stub->Check(context, request, response);
      },
      [](const health::HealthCheckResponse& response) { return FromProto(response.status()); });
}

}  // namespace glean::client
