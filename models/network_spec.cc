#include "models/network_spec.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "models/input_limits.h"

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

int64_t NetworkSpec::ParameterCount(ModelKind kind) const {
  const int64_t channels = codec.channels(), n0 = layers.empty() ? 0 : layers[0].neurons;
  int64_t total = 0;
  if (kind != ModelKind::kGlean) total += channels * n0 + n0;  // Win bin
  for (size_t l = 0; l < layers.size(); ++l) {
    const int64_t n = layers[l].neurons, z = layers[l].z_units;
    if (kind != ModelKind::kFm) total += z * n + n;                              // Wz bz
    total += 2 * (n * n + n);                                                    // Wcl bcl Wh bh
    if (l + 1 < layers.size()) total += int64_t{layers[l + 1].neurons} * n + n;  // Whl bhl
    if (kind == ModelKind::kGlean) total += 2 * (n * z + z);                     // Wpm bpm Wps bps
  }
  return total + n0 * channels + channels;  // Wout bout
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
  if (layers.size() > static_cast<size_t>(kMaxLayers)) {
    return absl::InvalidArgumentError(
        absl::StrCat("architecture: ", layers.size(), " layers; at most ", kMaxLayers));
  }
  for (size_t i = 0; i < layers.size(); ++i) {
    const LayerSpec& l = layers[i];
    const std::string where = absl::StrCat("architecture: layer ", i + 1);
    if (l.neurons < 1 || l.neurons > kMaxNeurons) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " neurons = ", l.neurons, "; need 1..", kMaxNeurons));
    }
    if (kind == ModelKind::kGlean && (l.z_units < 1 || l.z_units > kMaxZUnits)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " z_units = ", l.z_units, "; need 1..", kMaxZUnits));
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
  if (timesteps < 2 || timesteps > kMaxTimesteps) {
    return absl::InvalidArgumentError(
        absl::StrCat("architecture: timesteps = ", timesteps, "; need 2..", kMaxTimesteps));
  }
  absl::Status codec_status = codec.Validate();
  if (!codec_status.ok())
    return absl::InvalidArgumentError(absl::StrCat("architecture: ", codec_status.message()));
  // Every count above is bounded, so this product cannot overflow 64 bits.
  if (const int64_t n = ParameterCount(kind); n > kMaxParameters) {
    return absl::InvalidArgumentError(
        absl::StrCat("architecture: ", n, " parameters; at most ", kMaxParameters));
  }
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
  // A validated spec has at most kMaxParameters weights, so the running total fits an int.
  assert(int64_t{total_} + int64_t{rows} * cols <= kMaxParameters);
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
