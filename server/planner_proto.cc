#include "server/planner_proto.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "models/io/architecture_proto.h"
#include "models/plan_request.h"

namespace glean::server {
namespace {

absl::Status CheckFrame(const google::protobuf::RepeatedField<double>& values,
                        const std::vector<int>& dims, const models::Codec& codec,
                        const std::string& field, models::VecX<double>* out) {
  if (values.size() != static_cast<int>(dims.size())) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", values.size(), " values given; the model needs ", dims.size()));
  }
  out->resize(values.size());
  for (int i = 0; i < values.size(); ++i) {
    const double v = values[i];
    const models::DimCodec& dim = codec.dim(dims[i]);
    if (!std::isfinite(v)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, "[", i, "] (", dim.name, ") = ", v, " is not finite"));
    }
    if (v < dim.min || v > dim.max) {
      return absl::InvalidArgumentError(absl::StrCat(field, "[", i, "] (", dim.name, ") = ", v,
                                                     " is outside the codec range [", dim.min, ", ",
                                                     dim.max, "]"));
    }
    (*out)[i] = v;
  }
  return absl::OkStatus();
}

absl::Status OutOfRange(const std::string& field, double value, const std::string& limit) {
  return absl::InvalidArgumentError(absl::StrCat(field, " = ", value, "; need ", limit));
}

std::vector<int> AllDims(const models::NetworkSpec& spec) {
  std::vector<int> dims(spec.codec.raw_dims());
  for (int d = 0; d < static_cast<int>(dims.size()); ++d) dims[d] = d;
  return dims;
}

std::vector<int> GoalDims(const models::NetworkSpec& spec) {
  return spec.goal_dims.empty() ? AllDims(spec) : spec.goal_dims;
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

absl::Status ValidatePlanRequest(const glean::v1::PlanRequest& request, const models::Model& model,
                                 const models::PlanLimits& limits, PlanInputs* inputs) {
  const models::NetworkSpec& spec = model.spec;
  if (absl::Status s =
          CheckFrame(request.initial(), AllDims(spec), spec.codec, "initial", &inputs->initial);
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          CheckFrame(request.goal(), GoalDims(spec), spec.codec, "goal", &inputs->goal);
      !s.ok()) {
    return s;
  }
  const glean::v1::PlanOptions& o = request.options();
  models::RequestedOptions requested;
  requested.iterations = o.iterations();
  requested.rate = o.rate();
  requested.candidates = o.candidates();
  requested.seed = o.seed();
  requested.progress_interval = o.progress_interval();
  requested.hold_frames = o.hold_frames();
  requested.hold_dims.assign(o.hold_dims().begin(), o.hold_dims().end());
  absl::StatusOr<models::PlanOptions> options =
      models::RequestedPlanOptions(model, requested, limits);
  if (!options.ok()) return options.status();
  inputs->options = *std::move(options);
  inputs->options.all_candidates = o.return_all_candidates();
  inputs->options.progress_plan = o.include_best_plan();
  inputs->limits = limits;
  return absl::OkStatus();
}

absl::Status ValidateControlStart(const glean::v1::ControlStart& start, const models::Model& model,
                                  const models::PlanLimits& limits, ControlInputs* inputs) {
  const models::NetworkSpec& spec = model.spec;
  const int T = spec.timesteps;
  if (absl::Status s = CheckFrame(start.first_frame(), AllDims(spec), spec.codec,
                                  "start.first_frame", &inputs->first_frame);
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          CheckFrame(start.goal(), GoalDims(spec), spec.codec, "start.goal", &inputs->goal);
      !s.ok()) {
    return s;
  }
  models::OnlinePlanOptions& o = inputs->options;
  o = models::OnlinePlanOptions{};
  o.first =
      models::ApplyRequestedOptions(model, start.iterations(), start.rate(), start.candidates(),
                                    start.seed(), start.progress_interval());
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
  o.first.hold_frames = start.hold_frames();
  o.first.hold_dims.assign(start.hold_dims().begin(), start.hold_dims().end());
  if (absl::Status s = models::CheckOnlinePlanOptions(o, limits, T, spec.codec.raw_dims());
      !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("start.", s.message()));
  }
  if (absl::Status s = models::CheckProgressInterval("start.progress_interval",
                                                     start.progress_interval(), o.first.iterations);
      !s.ok()) {
    return s;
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
  return CheckFrame(observation.values(), AllDims(model.spec), model.spec.codec,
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
