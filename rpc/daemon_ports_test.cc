#include "rpc/daemon_ports.h"

#include <memory>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "gtest/gtest.h"
#include "rpc/rpc_testing.h"
#include "tests/testing/temp_dir.h"

namespace glean::rpc {
namespace {

using HealthResponse = ::grpc::health::v1::HealthCheckResponse;
using testing::FixedStatusSimulator;
using testing::HealthOf;

TEST(DaemonPortsTest, AnUnguardedHostBeyondLoopbackIsRefusedBeforeAnythingListens) {
  DaemonPortsOptions options = LoopbackPorts(0, "127.0.0.1:0");
  options.host = "0.0.0.0";
  absl::StatusOr<std::unique_ptr<DaemonPorts>> ports = DaemonPorts::Open(options);
  ASSERT_FALSE(ports.ok());
  EXPECT_EQ(ports.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StrContains(ports.status().message(), "needs --tls_cert and --tls_key"))
      << ports.status();
}

TEST(DaemonPortsTest, AMissingTokenFileIsNamed) {
  DaemonPortsOptions options = LoopbackPorts(0, "127.0.0.1:0");
  options.security.tokens.token_file = "/nonexistent-dir/tokens";
  absl::StatusOr<std::unique_ptr<DaemonPorts>> ports = DaemonPorts::Open(options);
  ASSERT_FALSE(ports.ok());
  EXPECT_EQ(ports.status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(absl::StrContains(ports.status().message(), "/nonexistent-dir/tokens"))
      << ports.status();
}

TEST(DaemonPortsTest, ListenServesHealthPerServiceAndAnnounceWritesBothPorts) {
  DaemonPortsOptions options = LoopbackPorts(0, "127.0.0.1:0");
  options.port_file = ::glean::testing::MakeTempDir("daemon_ports_test_") + "/ports";
  absl::StatusOr<std::unique_ptr<DaemonPorts>> opened = DaemonPorts::Open(options);
  ASSERT_TRUE(opened.ok()) << opened.status();
  DaemonPorts& ports = **opened;
  EXPECT_FALSE(ports.auth()->enabled());
  EXPECT_FALSE(ports.listening());

  FixedStatusSimulator service(absl::OkStatus());
  ASSERT_TRUE(ports
                  .Listen(std::make_shared<prometheus::Registry>(), {&service},
                          {glean::v1::Simulator::service_full_name()})
                  .ok());
  ASSERT_TRUE(ports.listening());
  EXPECT_EQ(HealthOf(ports.grpc_port(), ""), HealthResponse::SERVING);
  EXPECT_EQ(HealthOf(ports.grpc_port(), "glean.v1.Simulator"), HealthResponse::SERVING);
  EXPECT_GT(ports.metrics_port(), 0);

  ASSERT_TRUE(ports.Announce("glean-test", "0.1.0").ok());
  absl::StatusOr<std::string> contents = ReadFile(options.port_file);
  ASSERT_TRUE(contents.ok()) << contents.status();
  EXPECT_EQ(*contents, absl::StrCat("grpc_port=", ports.grpc_port(),
                                    "\nmetrics_port=", ports.metrics_port(), "\n"));
  ports.server().Shutdown(absl::ZeroDuration());
}

}  // namespace
}  // namespace glean::rpc
