#include "server/planner_proto.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "models/io/architecture_proto.h"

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

// The plan options a request asks for: the model's defaults, with each field the request sets
// (non-zero) taking their place.
models::PlanOptions RequestedPlanOptions(const models::Model& model, int iterations, double rate,
                                         int candidates, uint64_t seed, int progress_interval) {
  models::PlanOptions p = models::DefaultPlanOptions(model);
  if (iterations != 0) p.iterations = iterations;
  if (rate != 0) p.rate = rate;
  if (candidates != 0) p.candidates = candidates;
  p.progress_interval = progress_interval == 0 ? 10 : progress_interval;
  p.seed = seed;
  p.batch_shards = std::min(p.batch_shards, p.candidates);
  return p;
}

// 0 asks for the default; the models' check knows only the value it was given.
absl::Status CheckProgressInterval(const std::string& field, int requested, int iterations) {
  if (requested < 0 || requested > iterations) {
    return OutOfRange(field, requested,
                      absl::StrCat("0..", iterations, " (the iterations; 0: 10)"));
  }
  return absl::OkStatus();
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
  const int D = spec.codec.raw_dims();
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
  models::PlanOptions& p = inputs->options;
  p = RequestedPlanOptions(model, o.iterations(), o.rate(), o.candidates(), o.seed(),
                           o.progress_interval());
  p.all_candidates = o.return_all_candidates();
  p.progress_plan = o.include_best_plan();
  p.hold_frames = o.hold_frames();
  p.hold_dims.assign(o.hold_dims().begin(), o.hold_dims().end());
  if (absl::Status s = models::CheckPlanOptions(p, limits, spec.timesteps, D); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("options.", s.message()));
  }
  if (absl::Status s =
          CheckProgressInterval("options.progress_interval", o.progress_interval(), p.iterations);
      !s.ok()) {
    return s;
  }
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
  o.first = RequestedPlanOptions(model, start.iterations(), start.rate(), start.candidates(),
                                 start.seed(), start.progress_interval());
  if (start.step_iterations() != 0) o.step_iterations = start.step_iterations();
  if (start.step_candidates() != 0) o.step_candidates = start.step_candidates();
  o.window = start.window();
  if (start.observed_weight() != 0) o.observed_weight = start.observed_weight();
  if (absl::Status s = models::CheckOnlinePlanOptions(o, limits, T, spec.codec.raw_dims());
      !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("start.", s.message()));
  }
  if (absl::Status s = CheckProgressInterval("start.progress_interval", start.progress_interval(),
                                             o.first.iterations);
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
  const models::Trajectory& plan = step.result.plan;
  const int first = step.frame + 1;
  const int n = std::max(0, std::min<int>(commands_ahead, static_cast<int>(plan.rows()) - first));
  const models::Trajectory commands = plan.middleRows(std::min<int>(first, plan.rows()), n);
  proto->set_frame(step.frame);
  TrajectoryToProto(commands, spec, proto->mutable_commands());
  if (include_plan) TrajectoryToProto(plan, spec, proto->mutable_plan());
  proto->set_iterations(step.result.iterations);
  proto->set_loss(step.result.loss);
  proto->set_reconstruction(step.result.reconstruction);
  proto->set_goal_error(step.result.goal_error);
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
  proto->set_goal_deviation(r.goal_error);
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
  proto->set_goal_error(p.goal_error);
  proto->set_kld(p.kld);
  if (p.best_plan.size() > 0) TrajectoryToProto(p.best_plan, spec, proto->mutable_best_plan());
}

}  // namespace glean::server
