#include "rpc/daemon_ports.h"

#include <utility>

#include "base/status_macros.h"
#include "rpc/serving_notice.h"

namespace glean::rpc {

DaemonPortsOptions LoopbackPorts(int port, const std::string& metrics_address) {
  DaemonPortsOptions options;
  options.port = port;
  options.metrics_address = metrics_address;
  return options;
}

absl::StatusOr<std::unique_ptr<DaemonPorts>> DaemonPorts::Open(const DaemonPortsOptions& options) {
  GLEAN_RETURN_IF_ERROR(CheckExposure(options.host, options.metrics_address, options.security));
  GLEAN_ASSIGN_OR_RETURN(TokenAuth auth, TokenAuth::Load(options.security.tokens));
  std::unique_ptr<DaemonPorts> ports(new DaemonPorts(options));
  ports->auth_ = std::move(auth);
  return ports;
}

absl::Status DaemonPorts::Listen(const std::shared_ptr<prometheus::Registry>& registry,
                                 const std::vector<grpc::Service*>& services,
                                 const std::vector<std::string>& health_services) {
  GLEAN_ASSIGN_OR_RETURN(metrics_, MetricsEndpoint::Start(options_.metrics_address, registry,
                                                          options_.security.metrics_auth_file));
  GrpcServerOptions grpc;
  grpc.host = options_.host;
  grpc.port = options_.port;
  grpc.tls = options_.security.tls;
  grpc.health_services = health_services;
  grpc.max_receive_message_bytes = options_.max_receive_message_bytes;
  GLEAN_ASSIGN_OR_RETURN(server_, GrpcServer::Start(grpc, services));
  return absl::OkStatus();
}

absl::Status DaemonPorts::Announce(const std::string& program, const std::string& version) const {
  return AnnounceServing({program, version, options_.host, grpc_port(), options_.metrics_address,
                          metrics_port(), options_.port_file});
}

}  // namespace glean::rpc
