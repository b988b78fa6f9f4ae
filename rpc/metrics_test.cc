#include "rpc/metrics.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

namespace glean::rpc {
namespace {

// GET http://127.0.0.1:<port><path> with HTTP/1.0 (the server closes after the answer); returns
// the whole answer, headers included, or "" when the connection failed.
std::string HttpGet(int port, const std::string& path) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  timeval timeout{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string answer;
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0) {
    const std::string request = absl::StrCat("GET ", path, " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n");
    if (send(fd, request.data(), request.size(), 0) == static_cast<ssize_t>(request.size())) {
      char buffer[4096];
      for (ssize_t n; (n = recv(fd, buffer, sizeof(buffer), 0)) > 0;) answer.append(buffer, n);
    }
  }
  close(fd);
  return answer;
}

TEST(MetricsTest, TheEndpointServesTheRegistryOnTheChosenPort) {
  auto registry = std::make_shared<prometheus::Registry>();
  AddCounter(*registry, "glean_test_requests_total", "Requests").Increment(3);
  AddGauge(*registry, "glean_test_queue_length", "Waiting requests").Set(5);
  AddHistogram(*registry, "glean_test_duration_seconds", "Durations", {0.1, 1}).Observe(0.5);
  AddBuildInfo(*registry, "glean_test_build_info", "Always 1", "1.2.3");

  absl::StatusOr<std::unique_ptr<MetricsEndpoint>> endpoint =
      MetricsEndpoint::Start("127.0.0.1:0", registry);
  ASSERT_TRUE(endpoint.ok()) << endpoint.status();
  ASSERT_GT((*endpoint)->port(), 0);
  const std::string answer = HttpGet((*endpoint)->port(), "/metrics");
  EXPECT_NE(answer.find("200 OK"), std::string::npos) << answer;
  for (const char* line :
       {"# HELP glean_test_requests_total Requests", "# TYPE glean_test_requests_total counter",
        "\nglean_test_requests_total 3\n", "\nglean_test_queue_length 5\n",
        "\nglean_test_duration_seconds_bucket{le=\"0.1\"} 0\n",
        "\nglean_test_duration_seconds_bucket{le=\"1\"} 1\n",
        "\nglean_test_duration_seconds_count 1\n",
        "\nglean_test_build_info{version=\"1.2.3\"} 1\n"}) {
    EXPECT_NE(answer.find(line), std::string::npos) << "missing '" << line << "' in\n" << answer;
  }
}

TEST(MetricsTest, ABusyPortIsUnavailableAndNamed) {
  auto registry = std::make_shared<prometheus::Registry>();
  absl::StatusOr<std::unique_ptr<MetricsEndpoint>> first =
      MetricsEndpoint::Start("127.0.0.1:0", registry);
  ASSERT_TRUE(first.ok()) << first.status();
  const std::string address = absl::StrCat("127.0.0.1:", (*first)->port());
  absl::StatusOr<std::unique_ptr<MetricsEndpoint>> second =
      MetricsEndpoint::Start(address, registry);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(second.status().message().find(
                absl::StrCat("metrics_address: cannot serve metrics on '", address, "'")),
            absl::string_view::npos)
      << second.status();
}

}  // namespace
}  // namespace glean::rpc
