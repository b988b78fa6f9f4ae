// A daemon's gRPC server: its services plus gRPC's own grpc.health.v1.Health and server
// reflection, listening on one address, plaintext or TLS.
#ifndef GLEAN_RPC_GRPC_SERVER_H_
#define GLEAN_RPC_GRPC_SERVER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "grpcpp/impl/service_type.h"
#include "grpcpp/server.h"
#include "rpc/server_tls.h"

namespace glean::rpc {

struct GrpcServerOptions {
  std::string host = "127.0.0.1";
  int port = 0;  // 0: any free port; port() says which
  TlsServerOptions tls;
  // The services health reports on by name ("glean.v1.Planner"), besides the server ("").
  std::vector<std::string> health_services;
  // The largest message a client may send; 0: gRPC's default (4 MiB).
  int max_receive_message_bytes = 0;
};

// A started gRPC server; its health says SERVING for the server as a whole (service "") and for
// each of health_services until SetNotServing. Owned by a daemon; the services it was started
// with must outlive it. Thread-safe (gRPC's server is).
class GrpcServer {
 public:
  // Listens on host:port with `services`, health and reflection; no other process may share the
  // port (SO_REUSEPORT is off). UNAVAILABLE naming the address when it cannot listen, saying so
  // when another process holds it; INVALID_ARGUMENT for TLS files it cannot use.
  static absl::StatusOr<std::unique_ptr<GrpcServer>> Start(
      const GrpcServerOptions& options, const std::vector<grpc::Service*>& services);
  ~GrpcServer();

  // The port it listens on (the chosen one when asked for port 0).
  int port() const { return port_; }

  // Health turns NOT_SERVING for "" and every named service (shutdown has begun).
  void SetNotServing();
  // Stops listening, waits up to `grace` for open calls, then cancels them. Idempotent.
  void Shutdown(absl::Duration grace);

 private:
  GrpcServer(std::unique_ptr<grpc::Server> server, int port);

  std::unique_ptr<grpc::Server> server_;
  const int port_;
};

}  // namespace glean::rpc

#endif  // GLEAN_RPC_GRPC_SERVER_H_
