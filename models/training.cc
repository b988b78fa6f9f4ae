#include "models/training.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "models/autoregressive_trainer.h"
#include "models/noise.h"
#include "models/pvrnn_trainer.h"

namespace glean::models {

double EpochLoss::total() const {
  double t = reconstruction;
  for (double c : complexity) t += c;
  return t;
}

absl::Status CheckTrainingInputs(const NetworkSpec& spec, const TrainOptions& options,
                                 const std::vector<MatR<double>>& targets) {
  const int S = static_cast<int>(targets.size()), T = spec.timesteps, C = spec.codec.channels();
  if (S < 1) return absl::InvalidArgumentError("training data: no sequences");
  if (!(options.learning_rate > 0) || !std::isfinite(options.learning_rate)) {
    return absl::InvalidArgumentError(
        absl::StrCat("learning_rate = ", options.learning_rate, "; need > 0"));
  }
  if (!(options.dropout >= 0 && options.dropout < 1)) {
    return absl::InvalidArgumentError(absl::StrCat("dropout = ", options.dropout, "; need [0, 1)"));
  }
  if (options.batch_shards < 1 || options.batch_shards > S) {
    return absl::InvalidArgumentError(
        absl::StrCat("batch_shards = ", options.batch_shards, "; need 1..", S, " (the sequences)"));
  }
  for (int n = 0; n < S; ++n) {
    if (targets[n].rows() != T || targets[n].cols() != C) {
      return absl::InvalidArgumentError(absl::StrCat("training sequence ", n, " is ",
                                                     targets[n].rows(), " x ", targets[n].cols(),
                                                     "; need ", T, " x ", C));
    }
  }
  return absl::OkStatus();
}

AdamOptions MakeAdamOptions(const TrainOptions& o) {
  AdamOptions a;
  a.learning_rate = o.learning_rate;
  a.epsilon = o.adam_epsilon > 0 ? o.adam_epsilon : o.learning_rate / 10;
  return a;
}

VecX<float> GlorotNormalWeights(const std::vector<TensorSlot>& slots, int total, uint64_t seed) {
  VecX<float> weights = VecX<float>::Zero(total);
  const CounterRng rng = NoiseStream(seed, NoisePurpose::kInit, 0);
  uint64_t draw = 0;
  for (const TensorSlot& t : slots) {
    if (t.name[0] != 'W') continue;  // biases stay zero
    // TF's glorot_normal: a normal truncated at 2 s_raw, s_raw = sqrt(2 / (in + out)) / 0.8796...
    const double s_raw = std::sqrt(2.0 / (t.rows + t.cols)) / 0.87962566103423978;
    for (int i = 0; i < t.size(); ++i) {
      double v;
      do {
        v = NormalAt(rng, draw++);
      } while (std::abs(v) > 2.0);
      weights[t.offset + i] = static_cast<float>(v * s_raw);
    }
  }
  return weights;
}

TrainingState InitialStateFor(ModelKind kind, const NetworkSpec& spec, int sequences,
                              const TrainOptions& options) {
  if (kind == ModelKind::kGlean) return InitialState(spec, sequences, options);
  return AutoregressiveInitialState(kind, spec, sequences, options);
}

absl::StatusOr<std::unique_ptr<EpochTrainer>> CreateTrainer(
    ModelKind kind, const NetworkSpec& spec, const TrainOptions& options,
    const std::vector<MatR<double>>& targets, TrainingState state) {
  if (kind == ModelKind::kGlean) {
    auto t = PvrnnTrainer::Create(spec, options, targets, std::move(state));
    if (!t.ok()) return t.status();
    return std::unique_ptr<EpochTrainer>(*std::move(t));
  }
  auto t = AutoregressiveTrainer::Create(kind, spec, options, targets, std::move(state));
  if (!t.ok()) return t.status();
  return std::unique_ptr<EpochTrainer>(*std::move(t));
}

}  // namespace glean::models
