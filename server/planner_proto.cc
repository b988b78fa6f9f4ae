#include "server/planner_proto.h"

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
  std::vector<int> all_dims(D);
  for (int d = 0; d < D; ++d) all_dims[d] = d;
  const std::vector<int>& goal_dims = spec.goal_dims.empty() ? all_dims : spec.goal_dims;
  if (absl::Status s =
          CheckFrame(request.initial(), all_dims, spec.codec, "initial", &inputs->initial);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckFrame(request.goal(), goal_dims, spec.codec, "goal", &inputs->goal);
      !s.ok()) {
    return s;
  }
  const glean::v1::PlanOptions& o = request.options();
  models::PlanOptions& p = inputs->options;
  p = models::DefaultPlanOptions(model);
  if (o.iterations() != 0) p.iterations = o.iterations();
  if (o.rate() != 0) p.rate = o.rate();
  if (o.candidates() != 0) p.candidates = o.candidates();
  p.progress_interval = o.progress_interval() == 0 ? 10 : o.progress_interval();
  p.seed = o.seed();
  p.all_candidates = o.return_all_candidates();
  p.progress_plan = o.include_best_plan();
  p.batch_shards = std::min(p.batch_shards, p.candidates);
  p.hold_frames = o.hold_frames();
  p.hold_dims.assign(o.hold_dims().begin(), o.hold_dims().end());
  if (absl::Status s = models::CheckPlanOptions(p, limits, spec.timesteps, D); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("options.", s.message()));
  }
  // 0 asks for the default; the models' check knows only the value it was given.
  if (o.progress_interval() < 0 || o.progress_interval() > p.iterations) {
    return OutOfRange("options.progress_interval", o.progress_interval(),
                      absl::StrCat("0..", p.iterations, " (the iterations; 0: 10)"));
  }
  inputs->limits = limits;
  return absl::OkStatus();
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
