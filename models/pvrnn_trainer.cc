#include "models/pvrnn_trainer.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "models/noise.h"

namespace glean::models {
namespace {

// Per layer, A over every step: [T * sequences, 2 Z_l].
std::vector<AdaptationShape> PvrnnAdaptationShapes(const NetworkSpec& spec, int sequences) {
  std::vector<AdaptationShape> shapes;
  for (const LayerSpec& l : spec.layers) {
    shapes.push_back({spec.timesteps * sequences, 2 * l.z_units});
  }
  return shapes;
}

}  // namespace

TrainingState InitialState(const NetworkSpec& spec, int sequences, const TrainOptions& options) {
  return FreshTrainingState(ParamLayout(spec), PvrnnAdaptationShapes(spec, sequences), options);
}

PvrnnTrainer::PvrnnTrainer(const NetworkSpec& spec, const TrainOptions& options, int sequences)
    : spec_(spec), layout_(spec_), options_(options), sequences_(sequences) {}

absl::StatusOr<std::unique_ptr<PvrnnTrainer>> PvrnnTrainer::Create(
    const NetworkSpec& spec, const TrainOptions& options, const std::vector<MatR<double>>& targets,
    TrainingState state) {
  GLEAN_RETURN_IF_ERROR(spec.Validate());
  if (!(options.initial_frame_weight > 0) || !std::isfinite(options.initial_frame_weight)) {
    return absl::InvalidArgumentError(
        absl::StrCat("initial_frame_weight = ", options.initial_frame_weight, "; need > 0"));
  }
  std::unique_ptr<PvrnnTrainer> t(
      new PvrnnTrainer(spec, options, static_cast<int>(targets.size())));
  GLEAN_ASSIGN_OR_RETURN(
      t->loop_, TrainLoop::Create(t.get(), t->spec_, options, GradientNorm::kWhenClipping, targets,
                                  std::move(state)));
  return t;
}

std::vector<AdaptationShape> PvrnnTrainer::adaptation_shapes() const {
  return PvrnnAdaptationShapes(spec_, sequences_);
}

void PvrnnTrainer::AddShard(ShardRange range, const std::vector<MatR<double>>& targets) {
  const int T = spec_.timesteps, C = spec_.codec.channels(), B = range.rows;
  Shard shard;
  shard.first = range.first;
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
  for (const LayerSpec& l : spec_.layers) {
    in.a.emplace_back(2 * l.z_units, T * B);
    in.eps.emplace_back(l.z_units, T * B);
    shard.a_grad.emplace_back(2 * l.z_units, T * B);
    shard.a_rows.emplace_back(B, 2 * l.z_units);
  }
  shard.kernel = std::make_unique<PvrnnKernel<float>>(spec_, layout_, B);
  shards_.push_back(std::move(shard));
}

void PvrnnTrainer::BeginPass(const TrainingState& state) {
  fused_.Compute(spec_, layout_, state.weights.data());
}

void PvrnnTrainer::RunShard(int s, const TrainingState& state, bool train,
                            const std::atomic<bool>* stop, float* weight_grad) {
  const int T = spec_.timesteps, S = sequences_, L = spec_.num_layers();
  const double inv_channels = 1.0 / spec_.codec.channels();
  const uint64_t epoch = static_cast<uint64_t>(state.epoch);
  const CounterRng posterior = NoiseStream(options_.seed, NoisePurpose::kPosterior, epoch);
  const CounterRng dropout = NoiseStream(options_.seed, NoisePurpose::kDropout, epoch);
  Shard& shard = shards_[s];
  ShardInputs<float>& in = shard.inputs;
  const int B = in.rows;
  for (int l = 0; l < L; ++l) {
    for (int k = 0; k < T; ++k) {
      in.a[l].middleCols(k * B, B) = state.a[l].middleRows(k * S + shard.first, B).transpose();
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
  shard.kernel->Forward(state.weights.data(), fused_, in);
  if (!train) return;
  shard.kernel->Backward(state.weights.data(), fused_, in, weight_grad, &shard.a_grad);
}

void PvrnnTrainer::AdaptationGradients(std::vector<GradientGroup>* groups) {
  // Each shard keeps its own rows' gradients: clipping scales them where they are.
  for (Shard& shard : shards_) {
    for (MatR<float>& g : shard.a_grad) groups->emplace_back(g.data(), g.size());
  }
}

void PvrnnTrainer::StepAdaptation(ThreadPool* pool, TrainingState* state) {
  const int T = spec_.timesteps, S = sequences_, L = spec_.num_layers();
  const float a_step = state->a_adam.BeginStep();
  // Each shard owns its sequences' rows of A, so it applies their Adam update itself.
  pool->ParallelFor(static_cast<int>(shards_.size()), [&](int s) {
    Shard& shard = shards_[s];
    const int B = shard.inputs.rows;
    int a_offset = 0;
    for (int l = 0; l < L; ++l) {
      const int cols = static_cast<int>(state->a[l].cols());
      for (int k = 0; k < T; ++k) {
        const int row = k * S + shard.first;
        shard.a_rows[l] = shard.a_grad[l].middleCols(k * B, B).transpose();
        state->a_adam.Update(state->a[l].data() + static_cast<Eigen::Index>(row) * cols,
                             shard.a_rows[l].data(), a_offset + row * cols, B * cols, a_step);
      }
      a_offset += static_cast<int>(state->a[l].size());
    }
  });
}

}  // namespace glean::models
