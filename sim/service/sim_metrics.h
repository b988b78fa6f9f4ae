// glean-sim's Prometheus metrics; rpc::MetricsEndpoint serves them.
#ifndef GLEAN_SIM_SERVICE_SIM_METRICS_H_
#define GLEAN_SIM_SERVICE_SIM_METRICS_H_

#include <memory>
#include <string>

#include "prometheus/counter.h"
#include "prometheus/family.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"

namespace glean::sim {

// Episodes by outcome ("success", "failure", "invalid_argument", "resource_exhausted", ...),
// their duration, demonstrations generated, queue length; stepped episodes: how many are open,
// how they ended, how long a step took (without the pacing wait) and how many steps came late.
// Thread-safe; owned by glean-sim's main.
class SimMetrics {
 public:
  explicit SimMetrics(const std::string& version);

  std::shared_ptr<prometheus::Registry> registry() { return registry_; }

  void EpisodeEnded(const std::string& outcome);
  void EpisodeRan(double wall_s, double simulated_s);
  void DemonstrationsGenerated(int count);
  void SetQueueLength(int jobs);
  void SteppedEpisodeOpened();
  void SteppedEpisodeEnded(const std::string& outcome);
  void StepTook(double wall_s);
  void StepLate();

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Counter>& episodes_;
  prometheus::Histogram& duration_;
  prometheus::Counter& simulated_;
  prometheus::Counter& demonstrations_;
  prometheus::Gauge& queue_length_;
  prometheus::Gauge& open_episodes_;
  prometheus::Family<prometheus::Counter>& stepped_episodes_;
  prometheus::Histogram& step_duration_;
  prometheus::Counter& late_steps_;
};

}  // namespace glean::sim

#endif  // GLEAN_SIM_SERVICE_SIM_METRICS_H_
