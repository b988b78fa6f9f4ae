#include "server/server_metrics.h"

#include <exception>
#include <utility>

#include "absl/strings/str_cat.h"

namespace glean::server {
namespace {

// Plans take from tens of milliseconds (2D) to several seconds (arm, or a queue).
const prometheus::Histogram::BucketBoundaries& DurationBuckets() {
  static const auto* buckets = new prometheus::Histogram::BucketBoundaries{
      0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120};
  return *buckets;
}

std::string ModelLabel(const std::string& model) { return model.empty() ? "unknown" : model; }

}  // namespace

ServerMetrics::ServerMetrics(const std::string& version)
    : registry_(std::make_shared<prometheus::Registry>()),
      plan_duration_(prometheus::BuildHistogram()
                         .Name("glean_plan_duration_seconds")
                         .Help("Planning time of plans that ran, from start to result")
                         .Register(*registry_)),
      queue_seconds_(prometheus::BuildHistogram()
                         .Name("glean_plan_queue_seconds")
                         .Help("Time plans waited in the queue before a planner thread took them")
                         .Register(*registry_)
                         .Add({}, DurationBuckets())),
      iterations_(prometheus::BuildCounter()
                      .Name("glean_plan_iterations_total")
                      .Help("Optimiser iterations run by plans")
                      .Register(*registry_)),
      plans_(prometheus::BuildCounter()
                 .Name("glean_plans_total")
                 .Help("Plan requests by model and outcome")
                 .Register(*registry_)),
      in_flight_(prometheus::BuildGauge()
                     .Name("glean_plans_in_flight")
                     .Help("Plans accepted and not yet ended (queued or running)")
                     .Register(*registry_)
                     .Add({})),
      queue_length_(prometheus::BuildGauge()
                        .Name("glean_plan_queue_length")
                        .Help("Plans waiting for a planner thread")
                        .Register(*registry_)
                        .Add({})),
      models_loaded_(prometheus::BuildGauge()
                         .Name("glean_models_loaded")
                         .Help("Models with at least one loaded version")
                         .Register(*registry_)
                         .Add({})),
      load_failures_(prometheus::BuildCounter()
                         .Name("glean_model_load_failures_total")
                         .Help("Model versions whose file failed to load")
                         .Register(*registry_)
                         .Add({})) {
  prometheus::BuildGauge()
      .Name("glean_build_info")
      .Help("Always 1; the labels say which glean-server runs")
      .Register(*registry_)
      .Add({{"version", version}})
      .Set(1);
}

void ServerMetrics::PlanEnded(const std::string& model, const std::string& outcome) {
  plans_.Add({{"model", ModelLabel(model)}, {"outcome", outcome}}).Increment();
}

void ServerMetrics::PlanRan(const std::string& model, double duration_s, int iterations) {
  plan_duration_.Add({{"model", ModelLabel(model)}}, DurationBuckets()).Observe(duration_s);
  iterations_.Add({{"model", ModelLabel(model)}}).Increment(iterations);
}

void ServerMetrics::PlanStarted(double queue_s) { queue_seconds_.Observe(queue_s); }
void ServerMetrics::SetInFlight(int plans) { in_flight_.Set(plans); }
void ServerMetrics::SetQueueLength(int plans) { queue_length_.Set(plans); }
void ServerMetrics::SetModelsLoaded(int models) { models_loaded_.Set(models); }
void ServerMetrics::AddModelLoadFailures(int failures) { load_failures_.Increment(failures); }

absl::StatusOr<std::unique_ptr<prometheus::Exposer>> StartMetricsEndpoint(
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

}  // namespace glean::server
