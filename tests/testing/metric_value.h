// One sample of a daemon's Prometheus exposition, read over loopback HTTP, for tests.
#ifndef GLEAN_TESTS_TESTING_METRIC_VALUE_H_
#define GLEAN_TESTS_TESTING_METRIC_VALUE_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <string>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"

namespace glean::testing {

// The whole HTTP response to GET /metrics from 127.0.0.1:port, with an Authorization header
// when `authorization` is not empty; empty when nothing answers.
inline std::string GetMetrics(int port, const std::string& authorization = "") {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string text;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
    std::string get = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n";
    if (!authorization.empty()) get += "Authorization: " + authorization + "\r\n";
    get += "\r\n";
    if (::write(fd, get.data(), get.size()) == static_cast<ssize_t>(get.size())) {
      char buf[4096];
      for (ssize_t n; (n = ::read(fd, buf, sizeof(buf))) > 0;) text.append(buf, n);
    }
  }
  ::close(fd);
  return text;
}

// GET /metrics from 127.0.0.1:port; the value of the sample named exactly `sample`, or -1.
inline double MetricValue(int port, const std::string& sample) {
  const std::string text = GetMetrics(port);
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    if (!absl::ConsumePrefix(&line, sample + " ")) continue;
    double v = -1;
    if (absl::SimpleAtod(line, &v)) return v;
  }
  return -1;
}

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_METRIC_VALUE_H_
