#include "cli/remote_plan_backend.h"

#include <cstdio>
#include <utility>

#include "absl/strings/str_format.h"
#include "base/status_macros.h"

namespace glean::cli {

RemotePlanBackend::RemotePlanBackend(std::string server, std::unique_ptr<client::Planner> planner,
                                     client::ModelInfo info)
    : server_(std::move(server)), planner_(std::move(planner)), info_(std::move(info)) {}

absl::StatusOr<std::unique_ptr<RemotePlanBackend>> RemotePlanBackend::Connect(
    const std::string& server, const std::string& model, int64_t version,
    const client::ConnectionOptions& connection) {
  GLEAN_ASSIGN_OR_RETURN(std::unique_ptr<client::Planner> planner,
                         client::Planner::Connect(server, connection));
  GLEAN_ASSIGN_OR_RETURN(client::ModelInfo info, planner->GetModel(model, version));
  return std::unique_ptr<RemotePlanBackend>(
      new RemotePlanBackend(server, std::move(planner), std::move(info)));
}

absl::StatusOr<client::PlanResult> RemotePlanBackend::Plan(
    const client::PlanRequest& request, const client::ProgressCallback& progress) {
  client::PlanRequest served = request;
  served.model = info_.name;
  served.version = info_.version;
  return planner_->Plan(served, progress, [&](const client::PlanAccepted& a) {
    std::fprintf(stderr, "plan %s accepted by %s (%s v%lld), %d ahead in the queue\n",
                 a.plan_id.c_str(), server_.c_str(), a.model.c_str(),
                 static_cast<long long>(a.version), a.queue_position);
  });
}

std::string RemotePlanBackend::Summary(const client::PlanRequest& request,
                                       const client::PlanResult& r) const {
  return absl::StrFormat(
      "plan %s with %s v%d (seed %d): candidate %d, loss %.4f, goal deviation %.3e, KLD_pq %.3f "
      "(%.4f per step), %d iterations%s in %.0f ms (queued %.0f ms)",
      r.plan_id, r.model, r.version, r.seed, r.best_candidate, r.loss, r.goal_deviation,
      r.kld_pq_sum, r.kld_pq_mean, r.iterations, r.converged ? " (converged)" : "",
      r.wall_time_s * 1e3, r.queue_time_s * 1e3);
}

}  // namespace glean::cli
