#include "models/network_spec.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace glean::models {

int NetworkSpec::total_neurons() const {
  int n = 0;
  for (const LayerSpec& l : layers) n += l.neurons;
  return n;
}

int NetworkSpec::neuron_offset(int l) const {
  int n = 0;
  for (int i = 0; i < l; ++i) n += layers[i].neurons;
  return n;
}

int NetworkSpec::max_z() const {
  int z = 0;
  for (const LayerSpec& l : layers) z = std::max(z, l.z_units);
  return z;
}

const char* ModelKindName(ModelKind kind) {
  switch (kind) {
    case ModelKind::kGlean:
      return "glean";
    case ModelKind::kFm:
      return "fm";
    case ModelKind::kSi:
      return "si";
  }
  return "glean";
}

absl::StatusOr<ModelKind> ParseModelKind(absl::string_view name, absl::string_view field) {
  if (name == "glean") return ModelKind::kGlean;
  if (name == "fm") return ModelKind::kFm;
  if (name == "si") return ModelKind::kSi;
  return absl::InvalidArgumentError(
      absl::StrCat(field, " = '", name, "'; need 'glean', 'fm' or 'si'"));
}

absl::Status NetworkSpec::Validate(ModelKind kind) const {
  if (layers.empty()) return absl::InvalidArgumentError("architecture: layers is empty; need >= 1");
  if (layers.size() > 16) {
    return absl::InvalidArgumentError(
        absl::StrCat("architecture: ", layers.size(), " layers; at most 16"));
  }
  for (size_t i = 0; i < layers.size(); ++i) {
    const LayerSpec& l = layers[i];
    const std::string where = absl::StrCat("architecture: layer ", i + 1);
    if (l.neurons < 1 || l.neurons > 4096) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " neurons = ", l.neurons, "; need 1..4096"));
    }
    if (kind == ModelKind::kGlean && (l.z_units < 1 || l.z_units > 4096)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " z_units = ", l.z_units, "; need 1..4096"));
    }
    if (kind == ModelKind::kFm && l.z_units != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " z_units = ", l.z_units, "; an fm model has none (0)"));
    }
    if (kind == ModelKind::kSi && l.z_units != l.neurons) {
      return absl::InvalidArgumentError(absl::StrCat(where, " z_units = ", l.z_units,
                                                     "; an si model has one z per neuron (",
                                                     l.neurons, ") at the first step"));
    }
    if (!std::isfinite(l.tau) || l.tau < 1) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " tau = ", l.tau, "; need a finite tau >= 1"));
    }
    if (!std::isfinite(l.w) || l.w < 0) {
      return absl::InvalidArgumentError(absl::StrCat(where, " meta_prior = ", l.w, "; need >= 0"));
    }
    if (kind != ModelKind::kGlean && l.w != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " meta_prior = ", l.w, "; an ", ModelKindName(kind),
                       " model has no z after the first step, so need 0"));
    }
  }
  if (!std::isfinite(w_init) || w_init < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("architecture: w_init = ", w_init, "; need >= 0"));
  }
  if (timesteps < 2 || timesteps > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("architecture: timesteps = ", timesteps, "; need 2..100000"));
  }
  absl::Status codec_status = codec.Validate();
  if (!codec_status.ok())
    return absl::InvalidArgumentError(absl::StrCat("architecture: ", codec_status.message()));
  std::vector<bool> in_goal(codec.raw_dims(), false);
  for (int g : goal_dims) {
    if (g < 0 || g >= codec.raw_dims()) {
      return absl::InvalidArgumentError(
          absl::StrCat("architecture: goal_dims has ", g, "; need 0..", codec.raw_dims() - 1));
    }
    in_goal[g] = true;
  }
  if (kind != ModelKind::kGlean && !codec.uniform_bins()) {
    return absl::InvalidArgumentError(absl::StrCat("architecture: every dim of an ",
                                                   ModelKindName(kind),
                                                   " model must have the same number of bins"));
  }
  if (kind == ModelKind::kFm) {
    if (w_init != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("architecture: w_init = ", w_init, "; an fm model has no z, so need 0"));
    }
    if (goal_dims.empty() || std::count(in_goal.begin(), in_goal.end(), false) == 0) {
      return absl::InvalidArgumentError(
          "architecture: goal_dims must leave some dims out for an fm model: the dims a goal "
          "does not give are the motor inputs its plans optimise");
    }
  }
  return absl::OkStatus();
}

int WeightLayout::Add(std::string name, int rows, int cols) {
  slots_.push_back({std::move(name), rows, cols, total_});
  total_ += rows * cols;
  return static_cast<int>(slots_.size()) - 1;
}

void WeightLayout::AddLatentInput(const NetworkSpec& spec, int l, Layer* ix) {
  const std::string s = absl::StrCat(l + 1);
  ix->Wz = Add("Wz" + s, spec.layers[l].z_units, spec.layers[l].neurons);
  ix->bz = Add("bz" + s, 1, spec.layers[l].neurons);
}

void WeightLayout::AddRecurrence(const NetworkSpec& spec, int l, Layer* ix) {
  const int n = spec.layers[l].neurons;
  const std::string s = absl::StrCat(l + 1);
  ix->Wcl = Add("Wcl" + s, n, n);
  ix->bcl = Add("bcl" + s, 1, n);
  if (l + 1 < spec.num_layers()) {
    ix->Whl = Add("Whl" + s, spec.layers[l + 1].neurons, n);
    ix->bhl = Add("bhl" + s, 1, n);
  }
  ix->Wh = Add("Wh" + s, n, n);
  ix->bh = Add("bh" + s, 1, n);
}

void WeightLayout::AddOutput(const NetworkSpec& spec) {
  w_out_ = Add("Wout", spec.layers[0].neurons, spec.codec.channels());
  b_out_ = Add("bout", 1, spec.codec.channels());
}

ParamLayout::ParamLayout(const NetworkSpec& spec) {
  for (int l = 0; l < spec.num_layers(); ++l) {
    const int n = spec.layers[l].neurons, z = spec.layers[l].z_units;
    const std::string s = absl::StrCat(l + 1);
    Layer ix;
    AddLatentInput(spec, l, &ix);
    AddRecurrence(spec, l, &ix);
    ix.Wpm = Add("Wpm" + s, n, z);
    ix.bpm = Add("bpm" + s, 1, z);
    ix.Wps = Add("Wps" + s, n, z);
    ix.bps = Add("bps" + s, 1, z);
    layers_.push_back(ix);
  }
  AddOutput(spec);
}

}  // namespace glean::models
