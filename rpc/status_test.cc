#include "rpc/status.h"

#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"

namespace glean::rpc {
namespace {

struct CodePair {
  absl::StatusCode absl_code;
  grpc::StatusCode grpc_code;
  std::string label;
};

// Every code of both libraries, side by side.
std::vector<CodePair> AllCodes() {
  return {
      {absl::StatusCode::kCancelled, grpc::StatusCode::CANCELLED, "cancelled"},
      {absl::StatusCode::kUnknown, grpc::StatusCode::UNKNOWN, "unknown"},
      {absl::StatusCode::kInvalidArgument, grpc::StatusCode::INVALID_ARGUMENT, "invalid_argument"},
      {absl::StatusCode::kDeadlineExceeded, grpc::StatusCode::DEADLINE_EXCEEDED,
       "deadline_exceeded"},
      {absl::StatusCode::kNotFound, grpc::StatusCode::NOT_FOUND, "not_found"},
      {absl::StatusCode::kAlreadyExists, grpc::StatusCode::ALREADY_EXISTS, "already_exists"},
      {absl::StatusCode::kPermissionDenied, grpc::StatusCode::PERMISSION_DENIED,
       "permission_denied"},
      {absl::StatusCode::kResourceExhausted, grpc::StatusCode::RESOURCE_EXHAUSTED,
       "resource_exhausted"},
      {absl::StatusCode::kFailedPrecondition, grpc::StatusCode::FAILED_PRECONDITION,
       "failed_precondition"},
      {absl::StatusCode::kAborted, grpc::StatusCode::ABORTED, "aborted"},
      {absl::StatusCode::kOutOfRange, grpc::StatusCode::OUT_OF_RANGE, "out_of_range"},
      {absl::StatusCode::kUnimplemented, grpc::StatusCode::UNIMPLEMENTED, "unimplemented"},
      {absl::StatusCode::kInternal, grpc::StatusCode::INTERNAL, "internal"},
      {absl::StatusCode::kUnavailable, grpc::StatusCode::UNAVAILABLE, "unavailable"},
      {absl::StatusCode::kDataLoss, grpc::StatusCode::DATA_LOSS, "data_loss"},
      {absl::StatusCode::kUnauthenticated, grpc::StatusCode::UNAUTHENTICATED, "unauthenticated"},
  };
}

TEST(StatusTest, OkIsOkWithNoMessage) {
  const grpc::Status status = ToGrpcStatus(absl::OkStatus());
  EXPECT_TRUE(status.ok());
  EXPECT_EQ(status.error_message(), "");
  EXPECT_EQ(OutcomeLabel(absl::StatusCode::kOk), "ok");
}

TEST(StatusTest, EveryErrorCodeKeepsItsCodeAndMessage) {
  for (const CodePair& pair : AllCodes()) {
    const std::string message = "field: value 7 for " + pair.label;
    const grpc::Status status = ToGrpcStatus(absl::Status(pair.absl_code, message));
    EXPECT_EQ(status.error_code(), pair.grpc_code) << pair.label;
    EXPECT_EQ(status.error_message(), message) << pair.label;
  }
}

TEST(StatusTest, EveryCodeHasALowerCaseLabel) {
  for (const CodePair& pair : AllCodes()) {
    EXPECT_EQ(OutcomeLabel(pair.absl_code), pair.label);
  }
}

}  // namespace
}  // namespace glean::rpc
