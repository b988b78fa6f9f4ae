// A daemon's gRPC server: its services plus gRPC's own grpc.health.v1.Health and server
// reflection, listening on one address.
#ifndef GLEAN_RPC_GRPC_SERVER_H_
#define GLEAN_RPC_GRPC_SERVER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "grpcpp/impl/service_type.h"
#include "grpcpp/server.h"

namespace glean::rpc {

struct GrpcServerOptions {
  std::string host = "0.0.0.0";
  int port = 0;  // 0: any free port; port() says which
};

// A started gRPC server; its health says SERVING for the server as a whole (service "") until
// SetNotServing. Owned by a daemon; the services it was started with must outlive it.
// Thread-safe (gRPC's server is).
class GrpcServer {
 public:
  // Listens on host:port with `services`, health and reflection. UNAVAILABLE naming the address
  // when it cannot listen.
  static absl::StatusOr<std::unique_ptr<GrpcServer>> Start(
      const GrpcServerOptions& options, const std::vector<grpc::Service*>& services);
  ~GrpcServer();

  // The port it listens on (the chosen one when asked for port 0).
  int port() const { return port_; }

  // Health turns NOT_SERVING (shutdown has begun).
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
