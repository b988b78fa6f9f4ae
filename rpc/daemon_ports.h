// The ports of a daemon and what guards them, wired the one way both daemons share: the loopback
// rule, the tokens its services check, the metrics endpoint, the gRPC server with health and
// reflection, and the serving notice that announces them.
#ifndef GLEAN_RPC_DAEMON_PORTS_H_
#define GLEAN_RPC_DAEMON_PORTS_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "grpcpp/impl/service_type.h"
#include "prometheus/registry.h"
#include "rpc/auth.h"
#include "rpc/daemon_security.h"
#include "rpc/grpc_server.h"
#include "rpc/metrics.h"

namespace glean::rpc {

struct DaemonPortsOptions {
  std::string host = "127.0.0.1";
  int port = 0;                                 // 0: any free port
  std::string metrics_address = "127.0.0.1:0";  // host:port; port 0: any free port
  std::string port_file;              // once serving: "grpc_port=N" and "metrics_port=N" lines
  DaemonSecurity security;            // beyond loopback: TLS and tokens, or insecure
  int max_receive_message_bytes = 0;  // 0: gRPC's default (4 MiB)
};

// A daemon's default ports: gRPC on 127.0.0.1:`port`, /metrics on `metrics_address`, unguarded.
DaemonPortsOptions LoopbackPorts(int port, const std::string& metrics_address);

// Opened in two steps, since the services need the tokens before the server can take the
// services: Open checks the loopback rule and loads the tokens, Listen starts the metrics
// endpoint and then the gRPC server. Owned by a daemon, which declares it after its services so
// that the server stops before they go. Thread-safe once listening (what it holds is).
class DaemonPorts {
 public:
  // INVALID_ARGUMENT for a port beyond loopback left unguarded or a bad token file, NOT_FOUND for
  // a token file that cannot be read (rpc/daemon_security.h, rpc/auth.h). Nothing listens yet.
  static absl::StatusOr<std::unique_ptr<DaemonPorts>> Open(const DaemonPortsOptions& options);

  // What the services check each call against.
  const TokenAuth* auth() const { return &auth_; }

  // Serves `registry` on /metrics, then `services` on host:port, with health SERVING for the
  // server ("") and for each of `health_services` by name. The services must outlive this.
  // UNAVAILABLE when an address cannot be bound. Call once.
  absl::Status Listen(const std::shared_ptr<prometheus::Registry>& registry,
                      const std::vector<grpc::Service*>& services,
                      const std::vector<std::string>& health_services);

  bool listening() const { return server_ != nullptr; }
  // Once listening.
  GrpcServer& server() { return *server_; }
  int grpc_port() const { return server_->port(); }
  int metrics_port() const { return metrics_->port(); }

  // The "<program> <version> serving ..." line on stderr and the port file (serving_notice.h).
  absl::Status Announce(const std::string& program, const std::string& version) const;

 private:
  explicit DaemonPorts(const DaemonPortsOptions& options) : options_(options) {}

  const DaemonPortsOptions options_;
  TokenAuth auth_;
  std::unique_ptr<MetricsEndpoint> metrics_;
  std::unique_ptr<GrpcServer> server_;
};

}  // namespace glean::rpc

#endif  // GLEAN_RPC_DAEMON_PORTS_H_
