// The Prometheus side both daemons share: one-line builders for metrics on a registry, and the
// HTTP endpoint that serves a registry's text exposition.
#ifndef GLEAN_RPC_METRICS_H_
#define GLEAN_RPC_METRICS_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "prometheus/counter.h"
#include "prometheus/exposer.h"
#include "prometheus/family.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"

namespace glean::rpc {

// An unlabelled counter, gauge or histogram named `name` on `registry`. The registry owns it.
prometheus::Counter& AddCounter(prometheus::Registry& registry, const std::string& name,
                                const std::string& help);
prometheus::Gauge& AddGauge(prometheus::Registry& registry, const std::string& name,
                            const std::string& help);
prometheus::Histogram& AddHistogram(prometheus::Registry& registry, const std::string& name,
                                    const std::string& help,
                                    const prometheus::Histogram::BucketBoundaries& buckets);
// A family of counters or histograms named `name`, for series told apart by labels.
prometheus::Family<prometheus::Counter>& AddCounterFamily(prometheus::Registry& registry,
                                                          const std::string& name,
                                                          const std::string& help);
prometheus::Family<prometheus::Histogram>& AddHistogramFamily(prometheus::Registry& registry,
                                                              const std::string& name,
                                                              const std::string& help);
// The gauge `name`{version="<version>"} = 1 that says which build runs.
void AddBuildInfo(prometheus::Registry& registry, const std::string& name, const std::string& help,
                  const std::string& version);

// Serves a registry on http://<address>/metrics. Owned by a daemon, which keeps it for as long as
// it serves; thread-safe (civetweb serves on its own threads, the registry is thread-safe).
class MetricsEndpoint {
 public:
  // `address` is "host:port"; port 0 picks a free port. With `auth_file` set (a file whose first
  // line is "user:password") /metrics asks for HTTP basic auth. UNAVAILABLE naming the address
  // when it cannot bind; INVALID_ARGUMENT naming --metrics_auth_file when the file will not do.
  static absl::StatusOr<std::unique_ptr<MetricsEndpoint>> Start(
      const std::string& address, const std::shared_ptr<prometheus::Registry>& registry,
      const std::string& auth_file = "");

  // The port it listens on (the chosen one when asked for port 0).
  int port() const { return port_; }

 private:
  MetricsEndpoint(std::unique_ptr<prometheus::Exposer> exposer, int port);

  std::unique_ptr<prometheus::Exposer> exposer_;
  const int port_;
};

}  // namespace glean::rpc

#endif  // GLEAN_RPC_METRICS_H_
