#include "server/planner_proto.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/types/span.h"
#include "base/status_macros.h"
#include "models/io/architecture_proto.h"
#include "models/plan_frames.h"

namespace glean::server {
namespace {

// A repeated field of raw values as models::CheckRawFrame checks it, copied out.
absl::Status ReadFrame(const google::protobuf::RepeatedField<double>& values,
                       const std::vector<int>& dims, const models::Codec& codec,
                       absl::string_view field, models::VecX<double>* out) {
  GLEAN_RETURN_IF_ERROR(
      models::CheckRawFrame(codec, dims, absl::MakeConstSpan(values.data(), values.size()), field));
  *out = Eigen::Map<const models::VecX<double>>(values.data(), values.size());
  return absl::OkStatus();
}

absl::Status OutOfRange(const std::string& field, double value, const std::string& limit) {
  return absl::InvalidArgumentError(absl::StrCat(field, " = ", value, "; need ", limit));
}

glean::v1::ModelKind KindOf(models::ModelKind kind) {
  switch (kind) {
    case models::ModelKind::kGlean:
      return glean::v1::MODEL_KIND_GLEAN;
    case models::ModelKind::kFm:
      return glean::v1::MODEL_KIND_FM;
    case models::ModelKind::kSi:
      return glean::v1::MODEL_KIND_SI;
  }
  return glean::v1::MODEL_KIND_UNSPECIFIED;
}

}  // namespace

models::PlanOptionsRequest PlanOptionsFromProto(const glean::v1::PlanOptions& proto) {
  models::PlanOptionsRequest r;
  r.iterations = proto.iterations();
  r.rate = proto.rate();
  r.candidates = proto.candidates();
  r.seed = proto.seed();
  r.progress_interval = proto.progress_interval();
  r.include_best_plan = proto.include_best_plan();
  r.return_all_candidates = proto.return_all_candidates();
  r.hold_frames = proto.hold_frames();
  r.hold_dims.assign(proto.hold_dims().begin(), proto.hold_dims().end());
  if (proto.has_warm_start()) r.warm_start = proto.warm_start();
  r.stop_window = proto.stop_window();
  r.stop_tolerance = proto.stop_tolerance();
  return r;
}

absl::Status ValidatePlanRequest(const glean::v1::PlanRequest& request, const models::Model& model,
                                 const models::PlanLimits& limits, PlanInputs* inputs) {
  const models::NetworkSpec& spec = model.spec;
  GLEAN_RETURN_IF_ERROR(
      ReadFrame(request.initial(), models::AllDims(spec), spec.codec, "initial", &inputs->initial));
  GLEAN_RETURN_IF_ERROR(
      ReadFrame(request.goal(), models::GoalDims(spec), spec.codec, "goal", &inputs->goal));
  GLEAN_ASSIGN_OR_RETURN(
      inputs->options,
      models::ResolvePlanOptions(model, PlanOptionsFromProto(request.options()), limits));
  inputs->limits = limits;
  return absl::OkStatus();
}

absl::Status ValidateControlStart(const glean::v1::ControlStart& start, const models::Model& model,
                                  const models::PlanLimits& limits, ControlInputs* inputs) {
  const models::NetworkSpec& spec = model.spec;
  const int T = spec.timesteps;
  GLEAN_RETURN_IF_ERROR(ReadFrame(start.first_frame(), models::AllDims(spec), spec.codec,
                                  "start.first_frame", &inputs->first_frame));
  GLEAN_RETURN_IF_ERROR(
      ReadFrame(start.goal(), models::GoalDims(spec), spec.codec, "start.goal", &inputs->goal));
  if (start.options().return_all_candidates()) {
    return absl::InvalidArgumentError(
        "start.options.return_all_candidates = true; a session returns no candidates");
  }
  models::OnlinePlanOptions& o = inputs->options;
  o = models::OnlinePlanOptions{};
  models::PlanOptionsRequest requested = PlanOptionsFromProto(start.options());
  if (!requested.warm_start.has_value()) requested.warm_start = models::WarmStartsByDefault(model);
  absl::StatusOr<models::PlanOptions> first = models::ResolvePlanOptions(model, requested, limits);
  if (!first.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("start.", first.status().message()));
  }
  o.first = *std::move(first);
  o.step_iterations = model.plan_defaults.step_iterations;
  if (start.step_iterations() != 0) o.step_iterations = start.step_iterations();
  if (start.step_candidates() != 0) o.step_candidates = start.step_candidates();
  o.window = start.window();
  if (start.observed_weight() != 0) o.observed_weight = start.observed_weight();
  if (start.goal_weight() != 0) o.goal_weight = start.goal_weight();
  switch (static_cast<int>(start.goal_weight_schedule())) {
    case glean::v1::GOAL_WEIGHT_SCHEDULE_UNSPECIFIED:
      break;
    case glean::v1::GOAL_WEIGHT_SCHEDULE_CONSTANT:
      o.goal_weight_schedule = models::GoalWeightSchedule::kConstant;
      break;
    case glean::v1::GOAL_WEIGHT_SCHEDULE_PER_OBSERVED_FRAME:
      o.goal_weight_schedule = models::GoalWeightSchedule::kPerObservedFrame;
      break;
    default:
      return OutOfRange("start.goal_weight_schedule", start.goal_weight_schedule(),
                        "0..2 (0: the server's, 1: constant, 2: per observed frame)");
  }
  if (start.command_smoothing() != 0) o.command_smoothing = start.command_smoothing();
  if (start.has_decode_posterior_mean()) o.decode_posterior_mean = start.decode_posterior_mean();
  if (absl::Status s = models::CheckOnlinePlanOptions(o, limits, T, spec.codec.raw_dims());
      !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("start.", s.message()));
  }
  inputs->commands_ahead = start.commands_ahead() == 0 ? 1 : start.commands_ahead();
  if (inputs->commands_ahead < 1 || inputs->commands_ahead > T - 1) {
    return OutOfRange("start.commands_ahead", start.commands_ahead(),
                      absl::StrCat("0..", T - 1, " (the frames after frame 0; 0: 1)"));
  }
  if (!std::isfinite(start.step_deadline_s()) || start.step_deadline_s() < 0) {
    return OutOfRange("start.step_deadline_s", start.step_deadline_s(),
                      ">= 0 seconds (0: no step deadline)");
  }
  inputs->step_deadline = absl::Seconds(start.step_deadline_s());
  inputs->include_plan = start.include_plan();
  inputs->limits = limits;
  return absl::OkStatus();
}

absl::Status ValidateObservationValues(const glean::v1::ControlObservation& observation,
                                       const models::Model& model, models::VecX<double>* frame) {
  return ReadFrame(observation.values(), models::AllDims(model.spec), model.spec.codec,
                   "observation.values", frame);
}

void ControlStepToProto(const models::OnlineStep& step, const models::NetworkSpec& spec,
                        int commands_ahead, bool include_plan, glean::v1::ControlStep* proto) {
  const int n = std::min<int>(commands_ahead, static_cast<int>(step.commands.rows()));
  proto->set_frame(step.frame);
  TrajectoryToProto(step.commands.topRows(n), spec, proto->mutable_commands());
  if (include_plan) TrajectoryToProto(step.result.plan, spec, proto->mutable_plan());
  proto->set_iterations(step.result.iterations);
  proto->set_loss(step.result.loss);
  proto->set_reconstruction(step.result.reconstruction);
  proto->set_goal_deviation(step.result.goal_deviation);
  proto->set_kld_pq_sum(step.result.kld_sum);
  proto->set_observed_rmse(step.observed_rmse);
}

void ModelInfoToProto(const ServedModel& served, const std::vector<int64_t>& versions,
                      glean::v1::ModelInfo* info) {
  const models::Model& m = *served.model;
  info->set_name(served.name);
  info->set_version(served.version);
  for (int64_t v : versions) info->add_versions(v);
  info->set_kind(KindOf(m.kind));
  models::SpecToProto(m.spec, info->mutable_architecture());
  const int D = m.spec.codec.raw_dims();
  for (int d = 0; d < D; ++d) info->add_initial_dims(d);
  if (m.spec.goal_dims.empty()) {
    for (int d = 0; d < D; ++d) info->add_goal_dims(d);
  } else {
    for (int d : m.spec.goal_dims) info->add_goal_dims(d);
  }
  models::PlanDefaultsToProto(m.plan_defaults, info->mutable_plan_defaults());
  models::ProvenanceToProto(m, info->mutable_provenance());
}

void TrajectoryToProto(const models::Trajectory& t, const models::NetworkSpec& spec,
                       glean::v1::Trajectory* proto) {
  proto->set_steps(static_cast<int>(t.rows()));
  for (const models::DimCodec& d : spec.codec.dims()) {
    proto->add_names(d.name);
    proto->add_units(d.unit);
  }
  proto->mutable_values()->Reserve(static_cast<int>(t.size()));
  for (int k = 0; k < t.rows(); ++k) {
    for (int d = 0; d < t.cols(); ++d) proto->add_values(t(k, d));
  }
}

void PlanResultToProto(const models::PlanResult& r, const models::NetworkSpec& spec,
                       bool with_candidate_plans, glean::v1::PlanResult* proto) {
  TrajectoryToProto(r.plan, spec, proto->mutable_plan());
  proto->set_loss(r.loss);
  proto->set_reconstruction(r.reconstruction);
  for (double c : r.complexity) proto->add_complexity(c);
  proto->set_kld_pq_sum(r.kld_sum);
  proto->set_kld_pq_mean(r.kld_mean);
  proto->set_goal_deviation(r.goal_deviation);
  proto->set_iterations(r.iterations);
  proto->set_stop_reason(r.stop_reason == models::StopReason::kConverged
                             ? glean::v1::STOP_REASON_CONVERGED
                             : glean::v1::STOP_REASON_ITERATIONS);
  proto->set_best_candidate(r.best_candidate);
  for (size_t i = 0; i < r.candidate_loss.size(); ++i) {
    glean::v1::PlanCandidate* c = proto->add_candidates();
    c->set_loss(r.candidate_loss[i]);
    if (with_candidate_plans && i < r.candidates.size()) {
      TrajectoryToProto(r.candidates[i], spec, c->mutable_plan());
    }
  }
}

void PlanProgressToProto(const models::PlanProgress& p, const models::NetworkSpec& spec,
                         glean::v1::PlanProgress* proto) {
  proto->set_iteration(p.iteration);
  proto->set_best_loss(p.best_loss);
  proto->set_mean_loss(p.mean_loss);
  proto->set_goal_deviation(p.goal_deviation);
  proto->set_kld(p.kld);
  if (p.best_plan.size() > 0) TrajectoryToProto(p.best_plan, spec, proto->mutable_best_plan());
}

}  // namespace glean::server
