#include "models/pvrnn_trainer.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "models/noise.h"

namespace glean::models {
namespace {

int AdaptationSize(const NetworkSpec& spec, int sequences) {
  int n = 0;
  for (const LayerSpec& l : spec.layers) n += spec.timesteps * sequences * 2 * l.z_units;
  return n;
}

}  // namespace

TrainingState InitialState(const NetworkSpec& spec, int sequences, const TrainOptions& options) {
  const ParamLayout layout(spec);
  TrainingState state;
  state.weights = GlorotNormalWeights(layout.slots(), layout.total(), options.seed);
  for (const LayerSpec& l : spec.layers) {
    state.a.push_back(MatR<float>::Zero(spec.timesteps * sequences, 2 * l.z_units));
  }
  const AdamOptions adam = MakeAdamOptions(options);
  state.weights_adam = Adam<float>(layout.total(), adam);
  state.a_adam = Adam<float>(AdaptationSize(spec, sequences), adam);
  return state;
}

PvrnnTrainer::PvrnnTrainer(const NetworkSpec& spec, const TrainOptions& options,
                           TrainingState state, int sequences)
    : spec_(spec),
      layout_(spec_),
      options_(options),
      state_(std::move(state)),
      sequences_(sequences) {}

absl::StatusOr<std::unique_ptr<PvrnnTrainer>> PvrnnTrainer::Create(
    const NetworkSpec& spec, const TrainOptions& options, const std::vector<MatR<double>>& targets,
    TrainingState state) {
  if (absl::Status s = spec.Validate(); !s.ok()) return s;
  const int S = static_cast<int>(targets.size()), T = spec.timesteps, C = spec.codec.channels();
  if (absl::Status s = CheckTrainingInputs(spec, options, targets); !s.ok()) return s;
  if (!(options.initial_frame_weight > 0) || !std::isfinite(options.initial_frame_weight)) {
    return absl::InvalidArgumentError(
        absl::StrCat("initial_frame_weight = ", options.initial_frame_weight, "; need > 0"));
  }
  const ParamLayout layout(spec);
  if (state.weights.size() != layout.total() || state.a.size() != spec.layers.size() ||
      state.weights_adam.size() != layout.total() ||
      state.a_adam.size() != AdaptationSize(spec, S)) {
    return absl::InvalidArgumentError("training state does not fit the architecture and data");
  }
  for (int l = 0; l < spec.num_layers(); ++l) {
    if (state.a[l].rows() != T * S || state.a[l].cols() != 2 * spec.layers[l].z_units) {
      return absl::InvalidArgumentError(
          absl::StrCat("A of layer ", l + 1, " is ", state.a[l].rows(), " x ", state.a[l].cols(),
                       "; need ", T * S, " x ", 2 * spec.layers[l].z_units));
    }
  }

  // A restored state continues with the configured optimiser settings.
  state.weights_adam.set_options(MakeAdamOptions(options));
  state.a_adam.set_options(MakeAdamOptions(options));
  std::unique_ptr<PvrnnTrainer> t(new PvrnnTrainer(spec, options, std::move(state), S));
  const int threads = options.threads > 0 ? options.threads : ThreadPool::HardwareThreads();
  t->pool_ = std::make_unique<ThreadPool>(std::min(threads, options.batch_shards));
  t->weight_grad_.resize(t->layout_.total());
  for (int s = 0; s < options.batch_shards; ++s) {
    Shard shard;
    const ShardRange range = ShardOf(s, options.batch_shards, S);
    shard.first = range.first;
    const int B = range.rows;
    ShardInputs<float>& in = shard.inputs;
    in.rows = B;
    in.weighted_target.resize(C, T * B);
    in.log_target.resize(C, T * B);
    for (int k = 0; k < T; ++k) {
      for (int i = 0; i < B; ++i) {
        for (int c = 0; c < C; ++c) {
          // The reference feeds float32 data; tiny probabilities underflow to 0 there too.
          SetTarget(&in, c, k * B + i, static_cast<float>(targets[shard.first + i](k, c)));
        }
      }
    }
    in.frame_weight.resize(T * B);
    for (int k = 0; k < T; ++k) in.scored_steps.push_back(k);
    for (const LayerSpec& l : spec.layers) {
      in.a.emplace_back(2 * l.z_units, T * B);
      in.eps.emplace_back(l.z_units, T * B);
      shard.a_grad.emplace_back(2 * l.z_units, T * B);
      shard.a_rows.emplace_back(B, 2 * l.z_units);
    }
    shard.kernel = std::make_unique<PvrnnKernel<float>>(t->spec_, t->layout_, B);
    shard.weight_grad.resize(t->layout_.total());
    t->shards_.push_back(std::move(shard));
  }
  return t;
}

void PvrnnTrainer::StepAdaptation() {
  const int T = spec_.timesteps, S = sequences_, L = spec_.num_layers();
  const float a_step = state_.a_adam.BeginStep();
  // Each shard owns its sequences' rows of A, so it applies their Adam update itself.
  pool_->ParallelFor(static_cast<int>(shards_.size()), [&](int s) {
    Shard& shard = shards_[s];
    const int B = shard.inputs.rows;
    int a_offset = 0;
    for (int l = 0; l < L; ++l) {
      const int cols = static_cast<int>(state_.a[l].cols());
      for (int k = 0; k < T; ++k) {
        const int row = k * S + shard.first;
        shard.a_rows[l] = shard.a_grad[l].middleCols(k * B, B).transpose();
        state_.a_adam.Update(state_.a[l].data() + static_cast<Eigen::Index>(row) * cols,
                             shard.a_rows[l].data(), a_offset + row * cols, B * cols, a_step);
      }
      a_offset += static_cast<int>(state_.a[l].size());
    }
  });
}

std::optional<EpochLoss> PvrnnTrainer::Pass(bool train, const std::atomic<bool>* stop) {
  const int T = spec_.timesteps, S = sequences_, L = spec_.num_layers();
  const double inv_channels = 1.0 / spec_.codec.channels();
  const uint64_t epoch = static_cast<uint64_t>(state_.epoch);
  const CounterRng posterior = NoiseStream(options_.seed, NoisePurpose::kPosterior, epoch);
  const CounterRng dropout = NoiseStream(options_.seed, NoisePurpose::kDropout, epoch);
  fused_.Compute(spec_, layout_, state_.weights.data());

  pool_->ParallelFor(static_cast<int>(shards_.size()), [&](int s) {
    Shard& shard = shards_[s];
    ShardInputs<float>& in = shard.inputs;
    const int B = in.rows;
    for (int l = 0; l < L; ++l) {
      for (int k = 0; k < T; ++k) {
        in.a[l].middleCols(k * B, B) = state_.a[l].middleRows(k * S + shard.first, B).transpose();
      }
      FillNormals(posterior, l, shard.first, S, T, &in.eps[l]);
    }
    const double keep = 1.0 - options_.dropout;
    for (int k = 0; k < T; ++k) {
      for (int i = 0; i < B; ++i) {
        const uint64_t index = static_cast<uint64_t>(shard.first + i) * T + k;
        const bool kept = !train || options_.dropout == 0 || dropout.Uniform(index) <= keep;
        const double weight = train && k == 0 ? options_.initial_frame_weight : 1.0;
        in.frame_weight[k * B + i] =
            static_cast<float>(kept ? (train ? weight * inv_channels / keep : inv_channels) : 0.0);
      }
    }
    in.stop = stop;
    shard.kernel->Forward(state_.weights.data(), fused_, in);
    if (!train) return;
    shard.weight_grad.setZero();
    shard.kernel->Backward(state_.weights.data(), fused_, in, shard.weight_grad.data(),
                           &shard.a_grad);
  });
  // The updates wait for every shard's gradients, so that a stop leaves the state untouched.
  if (StopRequested(stop)) return std::nullopt;

  EpochLoss loss;
  loss.epoch = state_.epoch;
  loss.complexity.assign(L, 0.0);
  for (const Shard& shard : shards_) {  // fixed order: the sum does not depend on threads
    loss.reconstruction += shard.kernel->loss().reconstruction / T;
    for (int l = 0; l < L; ++l) loss.complexity[l] -= shard.kernel->loss().complexity[l] / T;
  }
  if (!train) return loss;

  StepAdaptation();
  weight_grad_.setZero();
  for (const Shard& shard : shards_) {
    weight_grad_ += shard.weight_grad;
  }
  state_.weights_adam.Step(state_.weights.data(), weight_grad_.data());
  ++state_.epoch;
  return loss;
}

}  // namespace glean::models
