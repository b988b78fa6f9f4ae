#include "rpc/metrics.h"

#include <exception>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "rpc/auth.h"

namespace glean::rpc {

prometheus::Counter& AddCounter(prometheus::Registry& registry, const std::string& name,
                                const std::string& help) {
  return prometheus::BuildCounter().Name(name).Help(help).Register(registry).Add({});
}

prometheus::Gauge& AddGauge(prometheus::Registry& registry, const std::string& name,
                            const std::string& help) {
  return prometheus::BuildGauge().Name(name).Help(help).Register(registry).Add({});
}

prometheus::Histogram& AddHistogram(prometheus::Registry& registry, const std::string& name,
                                    const std::string& help,
                                    const prometheus::Histogram::BucketBoundaries& buckets) {
  return prometheus::BuildHistogram().Name(name).Help(help).Register(registry).Add({}, buckets);
}

prometheus::Family<prometheus::Counter>& AddCounterFamily(prometheus::Registry& registry,
                                                          const std::string& name,
                                                          const std::string& help) {
  return prometheus::BuildCounter().Name(name).Help(help).Register(registry);
}

prometheus::Family<prometheus::Histogram>& AddHistogramFamily(prometheus::Registry& registry,
                                                              const std::string& name,
                                                              const std::string& help) {
  return prometheus::BuildHistogram().Name(name).Help(help).Register(registry);
}

void AddBuildInfo(prometheus::Registry& registry, const std::string& name, const std::string& help,
                  const std::string& version) {
  prometheus::BuildGauge()
      .Name(name)
      .Help(help)
      .Register(registry)
      .Add({{"version", version}})
      .Set(1);
}

namespace {

struct BasicAuth {
  std::string user;
  std::string password;
};

absl::StatusOr<BasicAuth> ReadBasicAuth(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--metrics_auth_file: cannot read ", path, ": ", text.status().message()));
  }
  absl::string_view line = *text;
  line = absl::StripAsciiWhitespace(line.substr(0, line.find('\n')));
  std::pair<std::string, std::string> parts = absl::StrSplit(line, absl::MaxSplits(':', 1));
  if (parts.first.empty() || parts.second.size() < 8) {
    return absl::InvalidArgumentError(
        absl::StrCat("--metrics_auth_file: ", path,
                     " line 1: need 'user:password' with a password of >= 8 characters"));
  }
  return BasicAuth{parts.first, parts.second};
}

}  // namespace

absl::StatusOr<std::unique_ptr<MetricsEndpoint>> MetricsEndpoint::Start(
    const std::string& address, const std::shared_ptr<prometheus::Registry>& registry,
    const std::string& auth_file) {
  BasicAuth auth;
  if (!auth_file.empty()) {
    GLEAN_ASSIGN_OR_RETURN(auth, ReadBasicAuth(auth_file));
  }
  // civetweb reports a failed bind by throwing; this is the one place that catches.
  std::unique_ptr<prometheus::Exposer> exposer;
  try {
    exposer = std::make_unique<prometheus::Exposer>(address, 2);
  } catch (const std::exception& e) {
    return absl::UnavailableError(
        absl::StrCat("metrics_address: cannot serve metrics on '", address, "': ", e.what()));
  }
  if (!auth_file.empty()) {
    exposer->RegisterAuth(
        [auth](const std::string& user, const std::string& password) {
          // Both compared, in constant time, whichever is wrong.
          const bool user_ok = TokensEqual(user, auth.user);
          const bool password_ok = TokensEqual(password, auth.password);
          return user_ok && password_ok;
        },
        "glean metrics");
  }
  exposer->RegisterCollectable(registry);
  const std::vector<int> ports = exposer->GetListeningPorts();
  const int port = ports.empty() ? 0 : ports.front();
  return std::unique_ptr<MetricsEndpoint>(new MetricsEndpoint(std::move(exposer), port));
}

MetricsEndpoint::MetricsEndpoint(std::unique_ptr<prometheus::Exposer> exposer, int port)
    : exposer_(std::move(exposer)), port_(port) {}

}  // namespace glean::rpc
