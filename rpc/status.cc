#include "rpc/status.h"

#include "absl/strings/ascii.h"

namespace glean::rpc {

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

std::string OutcomeLabel(absl::StatusCode code) {
  if (code == absl::StatusCode::kOk) return "ok";
  return absl::AsciiStrToLower(absl::StatusCodeToString(code));
}

grpc::ServerUnaryReactor* FinishUnary(grpc::CallbackServerContext* context,
                                      const absl::Status& status) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(ToGrpcStatus(status));
  return reactor;
}

}  // namespace glean::rpc
