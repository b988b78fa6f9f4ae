#include "server/server_metrics.h"

#include "rpc/metrics.h"

namespace glean::server {
namespace {

// Plans take from tens of milliseconds (2D) to several seconds (arm, or a queue).
const prometheus::Histogram::BucketBoundaries& DurationBuckets() {
  static const auto* buckets = new prometheus::Histogram::BucketBoundaries{
      0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120};
  return *buckets;
}

// A control step takes from about a millisecond (a few iterations of one 2D candidate) to a
// second (many iterations of arm candidates).
const prometheus::Histogram::BucketBoundaries& StepBuckets() {
  static const auto* buckets = new prometheus::Histogram::BucketBoundaries{
      0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5};
  return *buckets;
}

std::string ModelLabel(const std::string& model) { return model.empty() ? "unknown" : model; }

}  // namespace

ServerMetrics::ServerMetrics(const std::string& version)
    : registry_(std::make_shared<prometheus::Registry>()),
      plan_duration_(
          rpc::AddHistogramFamily(*registry_, "glean_plan_duration_seconds",
                                  "Planning time of plans that ran, from start to result")),
      queue_seconds_(rpc::AddHistogram(
          *registry_, "glean_plan_queue_seconds",
          "Time plans waited in the queue before a planner thread took them", DurationBuckets())),
      iterations_(rpc::AddCounterFamily(*registry_, "glean_plan_iterations_total",
                                        "Optimiser iterations run by plans")),
      plans_(rpc::AddCounterFamily(*registry_, "glean_plans_total",
                                   "Plan requests by model and outcome")),
      in_flight_(rpc::AddGauge(*registry_, "glean_plans_in_flight",
                               "Plans accepted and not yet ended (queued or running)")),
      queue_length_(rpc::AddGauge(*registry_, "glean_plan_queue_length",
                                  "Plans waiting for a planner thread")),
      models_loaded_(rpc::AddGauge(*registry_, "glean_models_loaded",
                                   "Models with at least one loaded version")),
      load_failures_(rpc::AddCounter(*registry_, "glean_model_load_failures_total",
                                     "Model versions whose file failed to load")),
      control_sessions_(
          rpc::AddGauge(*registry_, "glean_control_sessions",
                        "Control sessions open (started or waiting for their start)")),
      control_sessions_total_(rpc::AddCounterFamily(*registry_, "glean_control_sessions_total",
                                                    "Control sessions that ended, by outcome")),
      control_step_seconds_(rpc::AddHistogram(
          *registry_, "glean_control_step_duration_seconds",
          "Time from an observation's arrival to its step's reply", StepBuckets())),
      control_deadline_misses_(
          rpc::AddCounter(*registry_, "glean_control_deadline_misses_total",
                          "Control steps slower than their session's step deadline")) {
  rpc::AddBuildInfo(*registry_, "glean_build_info",
                    "Always 1; the labels say which glean-server runs", version);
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
void ServerMetrics::SetControlSessions(int sessions) { control_sessions_.Set(sessions); }

void ServerMetrics::ControlSessionEnded(const std::string& outcome) {
  control_sessions_total_.Add({{"outcome", outcome}}).Increment();
}

void ServerMetrics::ControlStepRan(double duration_s, bool deadline_missed) {
  control_step_seconds_.Observe(duration_s);
  if (deadline_missed) control_deadline_misses_.Increment();
}

}  // namespace glean::server
