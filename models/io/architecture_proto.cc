#include "models/io/architecture_proto.h"

#include "base/status_macros.h"

namespace glean::models {

absl::StatusOr<NetworkSpec> SpecFromProto(const glean::v1::Architecture& proto, ModelKind kind) {
  NetworkSpec spec;
  for (const auto& l : proto.layers())
    spec.layers.push_back({l.neurons(), l.z_units(), l.tau(), l.meta_prior()});
  spec.w_init = proto.w_init();
  spec.timesteps = proto.timesteps();
  std::vector<DimCodec> dims;
  for (const auto& d : proto.dims())
    dims.push_back({d.name(), d.unit(), d.min(), d.max(), d.sigma(), d.bins()});
  spec.codec = Codec(std::move(dims));
  spec.goal_dims.assign(proto.goal_dims().begin(), proto.goal_dims().end());
  GLEAN_RETURN_IF_ERROR(spec.Validate(kind));
  if (!spec.codec.uniform_bins()) {
    return absl::InvalidArgumentError("architecture: every dim must have the same number of bins");
  }
  return spec;
}

void SpecToProto(const NetworkSpec& spec, glean::v1::Architecture* proto) {
  proto->Clear();
  for (const LayerSpec& l : spec.layers) {
    auto* p = proto->add_layers();
    p->set_neurons(l.neurons);
    p->set_z_units(l.z_units);
    p->set_tau(l.tau);
    p->set_meta_prior(l.w);
  }
  proto->set_w_init(spec.w_init);
  proto->set_timesteps(spec.timesteps);
  for (const DimCodec& d : spec.codec.dims()) {
    auto* p = proto->add_dims();
    p->set_name(d.name);
    p->set_unit(d.unit);
    p->set_min(d.min);
    p->set_max(d.max);
    p->set_sigma(d.sigma);
    p->set_bins(d.bins);
  }
  for (int g : spec.goal_dims) proto->add_goal_dims(g);
}

PlanDefaults PlanDefaultsFromProto(const glean::v1::PlanDefaults& proto) {
  PlanDefaults d;
  if (proto.iterations() > 0) d.iterations = proto.iterations();
  if (proto.rate() > 0) d.rate = proto.rate();
  if (proto.candidates() > 0) d.candidates = proto.candidates();
  if (proto.step_iterations() > 0) d.step_iterations = proto.step_iterations();
  // 0 (and files from before the fields) keeps the cold defaults; a negative value is kept for
  // CheckPlanDefaults to refuse.
  d.warm_candidates = proto.warm_candidates();
  d.warm_iterations = proto.warm_iterations();
  return d;
}

void PlanDefaultsToProto(const PlanDefaults& d, glean::v1::PlanDefaults* proto) {
  proto->set_iterations(d.iterations);
  proto->set_rate(d.rate);
  proto->set_candidates(d.candidates);
  proto->set_step_iterations(d.step_iterations);
  proto->set_warm_candidates(d.warm_candidates);
  proto->set_warm_iterations(d.warm_iterations);
}

void ProvenanceToProto(const Model& m, glean::v1::TrainingProvenance* pv) {
  pv->set_epochs(m.provenance.epochs);
  pv->set_seed(m.provenance.seed);
  pv->set_final_reconstruction(m.provenance.final_reconstruction);
  for (double k : m.provenance.final_kld) pv->add_final_kld(k);
  pv->set_dataset_path(m.provenance.dataset_path);
  pv->set_dataset_digest(m.provenance.dataset_digest);
  pv->set_sequences(m.sequences);
  pv->set_config_text(m.provenance.config_text);
  pv->set_wall_time_s(m.provenance.wall_time_s);
  pv->set_glean_version(m.provenance.glean_version);
  const SweepOrigin& sweep = m.provenance.sweep;
  if (!sweep.sweep_id.empty()) {
    glean::v1::SweepOrigin* s = pv->mutable_sweep();
    s->set_sweep_id(sweep.sweep_id);
    s->set_trial(sweep.trial);
    s->set_grid(sweep.grid);
    s->set_criterion(sweep.criterion);
    s->set_why(sweep.why);
    s->set_refit(sweep.refit);
  }
}

}  // namespace glean::models
