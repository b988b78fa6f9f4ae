#include "rpc/drain.h"

#include <atomic>
#include <memory>

#include "absl/synchronization/notification.h"
#include "gtest/gtest.h"
#include "rpc/rpc_testing.h"

namespace glean::rpc {
namespace {

using HealthResponse = ::grpc::health::v1::HealthCheckResponse;
using testing::FixedStatusSimulator;
using testing::HealthOf;

constexpr int kUnavailable = -static_cast<int>(grpc::StatusCode::UNAVAILABLE);

class DrainTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<GrpcServer>> server =
        GrpcServer::Start(GrpcServerOptions(), {&service_});
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
  }

  FixedStatusSimulator service_{absl::OkStatus()};
  std::unique_ptr<GrpcServer> server_;
  WorkQueue work_{1, 4};
};

TEST_F(DrainTest, WorkInFlightFinishesWhileHealthSaysNotServing) {
  const int port = server_->port();
  absl::Notification refused;
  std::atomic<int> health_while_draining{0};
  std::atomic<bool> finished{false};
  auto job = [&] {
    refused.WaitForNotificationWithTimeout(absl::Seconds(10));
    health_while_draining = HealthOf(port, "");
    finished = true;
  };
  ASSERT_TRUE(work_.Submit(job).ok());
  DrainOptions options;
  options.timeout = absl::Seconds(20);
  options.refuse_new_work = [&] { refused.Notify(); };
  bool timed_out = false;
  options.on_timeout = [&] { timed_out = true; };

  EXPECT_TRUE(DrainAndStop(*server_, work_, options));
  EXPECT_TRUE(finished);
  EXPECT_FALSE(timed_out);
  EXPECT_EQ(health_while_draining, HealthResponse::NOT_SERVING);
  EXPECT_EQ(work_.Submit([] {}).status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(HealthOf(port, ""), kUnavailable);  // stopped
}

TEST_F(DrainTest, WorkLeftAtTheTimeoutIsHandedToOnTimeout) {
  absl::Notification release;
  ASSERT_TRUE(
      work_.Submit([&] { release.WaitForNotificationWithTimeout(absl::Seconds(20)); }).ok());
  DrainOptions options;
  options.timeout = absl::Milliseconds(100);
  int left = -1;
  options.on_timeout = [&] {
    left = work_.running() + work_.queued();
    release.Notify();
  };
  const absl::Time start = absl::Now();
  EXPECT_FALSE(DrainAndStop(*server_, work_, options));
  EXPECT_EQ(left, 1);
  EXPECT_LT(absl::Now() - start, absl::Seconds(10));
  EXPECT_EQ(HealthOf(server_->port(), ""), kUnavailable);
}

}  // namespace
}  // namespace glean::rpc
