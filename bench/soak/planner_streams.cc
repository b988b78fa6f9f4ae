#include "bench/soak/planner_streams.h"

#include <algorithm>

#include "absl/time/clock.h"

namespace glean::soak {

absl::StatusOr<PlannerWorkload> MakePlannerWorkload(client::Planner* planner,
                                                    const std::string& model, int iterations,
                                                    int candidates) {
  absl::StatusOr<client::ModelInfo> info = planner->GetModel(model);
  if (!info.ok()) return info.status();
  PlannerWorkload w;
  client::PlanRequest& r = w.request;
  r.model = model;
  r.options.iterations = iterations;
  r.options.candidates = candidates;
  r.options.progress_interval = std::max(1, iterations / 5);
  for (const client::DimensionInfo& d : info->dims) {
    r.initial.push_back(d.min + 0.5 * (d.max - d.min));
  }
  for (size_t g = 0; g < info->goal_dims.size(); ++g) {
    const client::DimensionInfo& d = info->dims[info->goal_dims[g]];
    r.goal.push_back(d.min + (g == 0 ? 0.2 : 0.8) * (d.max - d.min));
  }
  return w;
}

CallKind KindOfCall(int i) {
  switch (i % 10) {
    case 3:
      return CallKind::kCancelPlan;
    case 7:
      return CallKind::kClientDropped;
    default:
      return CallKind::kPlain;
  }
}

void RunPlannerStream(client::Planner* planner, const PlannerWorkload& workload, int stream,
                      const std::atomic<bool>& stop, Recorder* recorder) {
  client::PlanRequest request = workload.request;
  for (int i = 0; !stop.load(); ++i) {
    const CallKind kind = KindOfCall(i);
    request.options.seed = static_cast<uint64_t>(stream) * 1000000 + static_cast<uint64_t>(i);
    std::string plan_id;
    bool stopped = false;
    // The stop happens once, at the first progress event: the plan is then surely running.
    auto progress = [&](const client::PlanProgress&) {
      if (stopped || kind == CallKind::kPlain) return true;
      stopped = true;
      // A CancelPlan that finds the plan already ended (NOT_FOUND) is a race the plan wins;
      // the plan's own status is what the soak records.
      if (kind == CallKind::kCancelPlan) (void)planner->CancelPlan(plan_id);
      return kind != CallKind::kClientDropped;
    };
    auto accepted = [&](const client::PlanAccepted& a) { plan_id = a.plan_id; };
    const absl::Time t0 = absl::Now();
    absl::StatusOr<client::PlanResult> result = planner->Plan(request, progress, accepted);
    recorder->Record(kind, result.status().code(), absl::ToDoubleSeconds(absl::Now() - t0));
  }
}

}  // namespace glean::soak
