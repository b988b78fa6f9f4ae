#include "sim/service/sim_metrics.h"

#include <exception>

#include "absl/strings/str_cat.h"

namespace glean::sim {

SimMetrics::SimMetrics(const std::string& version)
    : registry_(std::make_shared<prometheus::Registry>()),
      episodes_(prometheus::BuildCounter()
                    .Name("glean_sim_episodes_total")
                    .Help("ExecutePlan requests by outcome")
                    .Register(*registry_)),
      duration_(prometheus::BuildHistogram()
                    .Name("glean_sim_episode_duration_seconds")
                    .Help("Wall time of executed episodes")
                    .Register(*registry_)
                    .Add({}, prometheus::Histogram::BucketBoundaries{0.005, 0.01, 0.025, 0.05, 0.1,
                                                                     0.25, 0.5, 1, 2.5, 5, 10})),
      simulated_(prometheus::BuildCounter()
                     .Name("glean_sim_simulated_seconds_total")
                     .Help("Simulated time of executed episodes")
                     .Register(*registry_)
                     .Add({})),
      demonstrations_(prometheus::BuildCounter()
                          .Name("glean_sim_demonstrations_total")
                          .Help("Demonstrations generated for GenerateDemonstrations")
                          .Register(*registry_)
                          .Add({})),
      queue_length_(prometheus::BuildGauge()
                        .Name("glean_sim_queue_length")
                        .Help("Requests waiting for an episode thread")
                        .Register(*registry_)
                        .Add({})) {
  prometheus::BuildGauge()
      .Name("glean_sim_build_info")
      .Help("Always 1; the labels say which glean-sim runs")
      .Register(*registry_)
      .Add({{"version", version}})
      .Set(1);
}

void SimMetrics::EpisodeEnded(const std::string& outcome) {
  episodes_.Add({{"outcome", outcome}}).Increment();
}

void SimMetrics::EpisodeRan(double wall_s, double simulated_s) {
  duration_.Observe(wall_s);
  simulated_.Increment(simulated_s);
}

void SimMetrics::DemonstrationsGenerated(int count) { demonstrations_.Increment(count); }
void SimMetrics::SetQueueLength(int jobs) { queue_length_.Set(jobs); }

absl::StatusOr<std::unique_ptr<prometheus::Exposer>> StartSimMetricsEndpoint(
    const std::string& address, const std::shared_ptr<prometheus::Registry>& registry) {
  // civetweb reports a failed bind by throwing; this is the one place that catches.
  try {
    auto exposer = std::make_unique<prometheus::Exposer>(address, 2);
    exposer->RegisterCollectable(registry);
    return exposer;
  } catch (const std::exception& e) {
    return absl::UnavailableError(
        absl::StrCat("metrics_address: cannot serve metrics on '", address, "': ", e.what()));
  }
}

}  // namespace glean::sim
