// Test helpers for rpc_test: a service to serve and a real health client.
#ifndef GLEAN_RPC_RPC_TESTING_H_
#define GLEAN_RPC_RPC_TESTING_H_

#include <chrono>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "glean/v1/simulator.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "rpc/status.h"

namespace glean::rpc::testing {

// A Simulator whose Describe ends with the status it was given (through FinishUnary); its other
// methods are unimplemented. Thread-safe (immutable).
class FixedStatusSimulator final : public glean::v1::Simulator::CallbackService {
 public:
  explicit FixedStatusSimulator(absl::Status status) : status_(std::move(status)) {}

  grpc::ServerUnaryReactor* Describe(grpc::CallbackServerContext* context,
                                     const glean::v1::DescribeRequest*,
                                     glean::v1::SimulatorDescription*) override {
    return FinishUnary(context, status_);
  }

 private:
  const absl::Status status_;
};

inline std::shared_ptr<grpc::Channel> LoopbackChannel(int port) {
  return grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials());
}

// What grpc.health.v1.Health/Check says of `service` ("" for the server), or the call's error
// code as a negative number.
inline int HealthOf(int port, const std::string& service) {
  auto stub = grpc::health::v1::Health::NewStub(LoopbackChannel(port));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok()) return -static_cast<int>(status.error_code());
  return response.status();
}

}  // namespace glean::rpc::testing

#endif  // GLEAN_RPC_RPC_TESTING_H_
