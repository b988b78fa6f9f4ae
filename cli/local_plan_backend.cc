#include "cli/local_plan_backend.h"

#include <cassert>
#include <utility>

#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "base/status_macros.h"
#include "models/io/model_file.h"
#include "models/plan.h"
#include "models/plan_frames.h"
#include "models/plan_options_request.h"
#include "server/planner_proto.h"

namespace glean::cli {
namespace {

client::ModelInfo DescribeModel(const models::Model& model) {
  client::ModelInfo info;
  info.name = model.name;
  info.timesteps = model.spec.timesteps;
  for (const models::DimCodec& d : model.spec.codec.dims()) {
    info.dims.push_back({d.name, d.unit, d.min, d.max});
  }
  info.goal_dims = model.spec.goal_dims;
  if (info.goal_dims.empty()) {
    for (int j = 0; j < model.spec.codec.raw_dims(); ++j) info.goal_dims.push_back(j);
  }
  const models::PlanOptions defaults = models::DefaultPlanOptions(model);
  info.default_iterations = defaults.iterations;
  info.default_rate = defaults.rate;
  info.default_candidates = defaults.candidates;
  info.default_step_iterations = model.plan_defaults.step_iterations;
  info.default_warm_candidates = model.plan_defaults.warm_candidates;
  info.default_warm_iterations = model.plan_defaults.warm_iterations;
  info.trained_epochs = model.provenance.epochs;
  info.trained_seed = model.provenance.seed;
  info.dataset_digest = model.provenance.dataset_digest;
  return info;
}

client::Trajectory ToClientTrajectory(const models::Trajectory& t, const client::ModelInfo& info) {
  client::Trajectory out;
  out.steps = static_cast<int>(t.rows());
  for (const client::DimensionInfo& d : info.dims) {
    out.names.push_back(d.name);
    out.units.push_back(d.unit);
  }
  out.values.assign(t.data(), t.data() + t.size());  // both row-major
  return out;
}

}  // namespace

models::PlanOptionsRequest PlanOptionsToModels(const client::PlanOptions& options) {
  glean::v1::PlanOptions wire;
  // The client library wrote these bytes from a value it holds; they parse.
  [[maybe_unused]] const bool parsed = wire.ParseFromString(client::SerializePlanOptions(options));
  assert(parsed);
  return server::PlanOptionsFromProto(wire);
}

LocalPlanBackend::LocalPlanBackend(models::Model model, int threads)
    : model_(std::move(model)), threads_(threads), info_(DescribeModel(model_)) {}

absl::StatusOr<std::unique_ptr<LocalPlanBackend>> LocalPlanBackend::Open(
    const std::string& model_path, int threads) {
  GLEAN_ASSIGN_OR_RETURN(models::Model model, models::ReadModelFile(model_path));
  return std::unique_ptr<LocalPlanBackend>(new LocalPlanBackend(std::move(model), threads));
}

absl::StatusOr<client::PlanResult> LocalPlanBackend::Plan(
    const client::PlanRequest& request, const client::ProgressCallback& progress) {
  // The service's own checks of the frames and the options, in its order and with its default
  // limits, so a request it would refuse is refused here in the same words.
  const models::NetworkSpec& spec = model_.spec;
  GLEAN_RETURN_IF_ERROR(
      models::CheckRawFrame(spec.codec, models::AllDims(spec), request.initial, "initial"));
  GLEAN_RETURN_IF_ERROR(
      models::CheckRawFrame(spec.codec, models::GoalDims(spec), request.goal, "goal"));
  GLEAN_ASSIGN_OR_RETURN(models::PlanOptions options,
                         models::ResolvePlanOptions(model_, PlanOptionsToModels(request.options),
                                                    models::PlanLimits()));
  options.threads = threads_;
  const models::VecX<double> initial =
      Eigen::Map<const models::VecX<double>>(request.initial.data(), request.initial.size());
  const models::VecX<double> goal =
      Eigen::Map<const models::VecX<double>>(request.goal.data(), request.goal.size());

  const absl::Time start = absl::Now();
  GLEAN_ASSIGN_OR_RETURN(
      models::PlanResult plan,
      models::Plan(model_, initial, goal, options, [&](const models::PlanProgress& p) {
        if (progress == nullptr) return true;
        client::Trajectory best;
        if (p.best_plan.size() > 0) best = ToClientTrajectory(p.best_plan, info_);
        return progress({p.iteration, p.best_loss, p.mean_loss, p.goal_deviation, p.kld, best});
      }));
  client::PlanResult result;
  result.plan = ToClientTrajectory(plan.plan, info_);
  result.loss = plan.loss;
  result.reconstruction = plan.reconstruction;
  result.complexity = plan.complexity;
  result.kld_pq_sum = plan.kld_sum;
  result.kld_pq_mean = plan.kld_mean;
  result.goal_deviation = plan.goal_deviation;
  result.iterations = plan.iterations;
  result.converged = plan.stop_reason == models::StopReason::kConverged;
  result.wall_time_s = absl::ToDoubleSeconds(absl::Now() - start);
  result.model = model_.name;
  result.seed = request.options.seed;
  result.best_candidate = plan.best_candidate;
  result.candidate_loss = plan.candidate_loss;
  for (const models::Trajectory& c : plan.candidates) {
    result.candidates.push_back(ToClientTrajectory(c, info_));
  }
  return result;
}

std::string LocalPlanBackend::Summary(const client::PlanRequest& request,
                                      const client::PlanResult& r) const {
  const int candidates =
      request.options.candidates > 0 ? request.options.candidates : info_.default_candidates;
  return absl::StrFormat(
      "plan with %s (seed %d): candidate %d of %d, loss %.4f, goal deviation %.3e, KLD_pq %.3f "
      "(%.4f per step), %d iterations%s in %.0f ms",
      r.model, r.seed, r.best_candidate, candidates, r.loss, r.goal_deviation, r.kld_pq_sum,
      r.kld_pq_mean, r.iterations, r.converged ? " (converged)" : "", r.wall_time_s * 1e3);
}

}  // namespace glean::cli
