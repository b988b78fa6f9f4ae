// glean-server's Prometheus metrics (docs/architecture.md sec. 4); rpc::MetricsEndpoint serves
// them.
#ifndef GLEAN_SERVER_SERVER_METRICS_H_
#define GLEAN_SERVER_SERVER_METRICS_H_

#include <memory>
#include <string>

#include "prometheus/counter.h"
#include "prometheus/family.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"

namespace glean::server {

// The metric families and their updates. Labels are the model name (only names the repository
// knows, so a stream of bad requests cannot create series) and the outcome. Thread-safe (the
// prometheus-cpp families are); owned by the server's main, shared by reference.
class ServerMetrics {
 public:
  explicit ServerMetrics(const std::string& version);

  prometheus::Registry& registry() { return *registry_; }
  std::shared_ptr<prometheus::Registry> shared_registry() { return registry_; }

  // A plan request that ended, with its outcome: "ok", "cancelled", "deadline_exceeded",
  // "invalid_argument", "not_found", "resource_exhausted", "unavailable" or "internal".
  // `model` is "" when the request named no known model.
  void PlanEnded(const std::string& model, const std::string& outcome);
  // A plan that ran: its planning time and the iterations it did.
  void PlanRan(const std::string& model, double duration_s, int iterations);
  void PlanStarted(double queue_s);
  void SetInFlight(int plans);
  void SetQueueLength(int plans);
  void SetModelsLoaded(int models);
  void AddModelLoadFailures(int failures);

  // Control sessions: how many are open; one that ended, with its outcome ("finished",
  // "cancelled", "timed_out", "error", "drained", or "rejected" for one refused before it
  // opened); a step that answered an observation, with its time and whether it was slower than
  // the session's step deadline.
  void SetControlSessions(int sessions);
  void ControlSessionEnded(const std::string& outcome);
  void ControlStepRan(double duration_s, bool deadline_missed);

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Histogram>& plan_duration_;
  prometheus::Histogram& queue_seconds_;
  prometheus::Family<prometheus::Counter>& iterations_;
  prometheus::Family<prometheus::Counter>& plans_;
  prometheus::Gauge& in_flight_;
  prometheus::Gauge& queue_length_;
  prometheus::Gauge& models_loaded_;
  prometheus::Counter& load_failures_;
  prometheus::Gauge& control_sessions_;
  prometheus::Family<prometheus::Counter>& control_sessions_total_;
  prometheus::Histogram& control_step_seconds_;
  prometheus::Counter& control_deadline_misses_;
};

}  // namespace glean::server

#endif  // GLEAN_SERVER_SERVER_METRICS_H_
