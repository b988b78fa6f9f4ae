#include "models/closed_loop_trainer.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "models/noise.h"

namespace glean::models {
namespace {

int AdaptationSize(ModelKind kind, const NetworkSpec& spec, int sequences) {
  if (kind != ModelKind::kSi) return 0;
  int n = 0;
  for (const LayerSpec& l : spec.layers) n += sequences * 2 * l.z_units;
  return n;
}

}  // namespace

TrainingState ClosedLoopInitialState(ModelKind kind, const NetworkSpec& spec, int sequences,
                                     const TrainOptions& options) {
  const ClosedLoopLayout layout(kind, spec);
  TrainingState state;
  state.weights = GlorotNormalWeights(layout.slots(), layout.total(), options.seed);
  if (kind == ModelKind::kSi) {
    for (const LayerSpec& l : spec.layers)
      state.a.push_back(MatR<float>::Zero(sequences, 2 * l.z_units));
  }
  const AdamOptions adam = MakeAdamOptions(options);
  state.weights_adam = Adam<float>(layout.total(), adam);
  state.a_adam = Adam<float>(AdaptationSize(kind, spec, sequences), adam);
  return state;
}

template <typename S>
void SetTrainingInputs(ModelKind kind, const NetworkSpec& spec, double closed_loop_ratio,
                       const std::vector<MatR<double>>& targets, int first, int rows,
                       ClosedLoopInputs<S>* in) {
  const int steps = ClosedLoopSteps(kind, spec), C = spec.codec.channels();
  const bool fm = kind == ModelKind::kFm;
  const double r = closed_loop_ratio;
  in->rows = rows;
  in->given.setZero(C, steps * rows);
  in->feedback.setConstant(C, static_cast<S>(r));
  // FM's motor channels (the dims a goal does not give) read the demonstrated motor values: the
  // forward model is conditioned on its motor commands.
  std::vector<bool> motor(C, false);
  if (fm) {
    std::vector<bool> in_goal(spec.codec.raw_dims(), false);
    for (int g : spec.goal_dims) in_goal[g] = true;
    for (int j = 0; j < spec.codec.raw_dims(); ++j) {
      if (in_goal[j]) continue;
      for (int q = 0; q < spec.codec.dim(j).bins; ++q) motor[spec.codec.offset(j) + q] = true;
      in->feedback.segment(spec.codec.offset(j), spec.codec.dim(j).bins).setZero();
    }
  }
  in->weighted_target.resize(C, steps * rows);
  in->log_target.resize(C, steps * rows);
  in->frame_weight.setZero(steps * rows);
  in->scored.assign(steps, true);
  for (int s = 0; s < steps; ++s) {
    for (int i = 0; i < rows; ++i) {
      const MatR<double>& seq = targets[first + i];
      const int col = s * rows + i;
      for (int c = 0; c < C; ++c) {
        // The reference feeds float32 data; tiny probabilities underflow to 0 there too.
        const float t = static_cast<float>(seq(fm ? s + 1 : s, c));
        SetClosedLoopTarget(in, c, col, static_cast<S>(t));
        if (fm && (s == 0 || motor[c])) {
          in->given(c, col) = static_cast<S>(static_cast<float>(seq(s, c)));
        } else if (s > 0) {
          in->given(c, col) = static_cast<S>((1 - r) * static_cast<float>(seq(fm ? s : s - 1, c)));
        }
      }
    }
  }
  in->a.clear();
  in->eps.clear();
  if (kind == ModelKind::kSi) {
    for (const LayerSpec& l : spec.layers) {
      in->a.push_back(MatR<S>::Zero(2 * l.z_units, rows));
      in->eps.push_back(MatR<S>::Zero(l.z_units, rows));
    }
  }
}

template <typename S>
void SetEpochDraws(ModelKind kind, const NetworkSpec& spec, const TrainOptions& options, int first,
                   int total, uint64_t epoch, bool train, ClosedLoopInputs<S>* in) {
  const int steps = ClosedLoopSteps(kind, spec), B = in->rows;
  const double inv_channels = 1.0 / spec.codec.channels(), keep = 1.0 - options.dropout;
  const CounterRng dropout = NoiseStream(options.seed, NoisePurpose::kDropout, epoch);
  for (int s = 0; s < steps; ++s) {
    for (int i = 0; i < B; ++i) {
      const uint64_t index = static_cast<uint64_t>(first + i) * steps + s;
      const bool kept = !train || options.dropout == 0 || dropout.Uniform(index) <= keep;
      in->frame_weight[s * B + i] =
          static_cast<S>(kept ? (train ? inv_channels / keep : inv_channels) : 0.0);
    }
  }
  if (kind != ModelKind::kSi) return;
  const CounterRng posterior = NoiseStream(options.seed, NoisePurpose::kPosterior, epoch);
  for (int l = 0; l < spec.num_layers(); ++l)
    FillNormals(posterior, l, first, total, 1, &in->eps[l]);
}

template <typename S>
double ClipByGlobalNorm(double clip, const std::vector<std::pair<S*, Eigen::Index>>& groups) {
  double sum = 0;
  for (const auto& [data, size] : groups)
    sum += Eigen::Map<const VecX<S>>(data, size).template cast<double>().squaredNorm();
  const double norm = std::sqrt(sum);
  if (clip > 0 && norm > clip) {
    const S scale = static_cast<S>(clip / norm);
    for (const auto& [data, size] : groups) Eigen::Map<VecX<S>>(data, size) *= scale;
  }
  return norm;
}

template void SetTrainingInputs<float>(ModelKind, const NetworkSpec&, double,
                                       const std::vector<MatR<double>>&, int, int,
                                       ClosedLoopInputs<float>*);
template void SetTrainingInputs<double>(ModelKind, const NetworkSpec&, double,
                                        const std::vector<MatR<double>>&, int, int,
                                        ClosedLoopInputs<double>*);
template void SetEpochDraws<float>(ModelKind, const NetworkSpec&, const TrainOptions&, int, int,
                                   uint64_t, bool, ClosedLoopInputs<float>*);
template void SetEpochDraws<double>(ModelKind, const NetworkSpec&, const TrainOptions&, int, int,
                                    uint64_t, bool, ClosedLoopInputs<double>*);
template double ClipByGlobalNorm<float>(double,
                                        const std::vector<std::pair<float*, Eigen::Index>>&);
template double ClipByGlobalNorm<double>(double,
                                         const std::vector<std::pair<double*, Eigen::Index>>&);

ClosedLoopTrainer::ClosedLoopTrainer(ModelKind kind, const NetworkSpec& spec,
                                     const TrainOptions& options, TrainingState state,
                                     int sequences)
    : kind_(kind),
      spec_(spec),
      layout_(kind, spec_),
      options_(options),
      state_(std::move(state)),
      sequences_(sequences) {}

absl::StatusOr<std::unique_ptr<ClosedLoopTrainer>> ClosedLoopTrainer::Create(
    ModelKind kind, const NetworkSpec& spec, const TrainOptions& options,
    const std::vector<MatR<double>>& targets, TrainingState state) {
  if (kind == ModelKind::kGlean) {
    return absl::InvalidArgumentError("ClosedLoopTrainer trains fm and si models, not glean");
  }
  if (absl::Status s = spec.Validate(kind); !s.ok()) return s;
  const int S = static_cast<int>(targets.size());
  if (absl::Status s = CheckTrainingInputs(spec, options, targets); !s.ok()) return s;
  if (!(options.closed_loop_ratio >= 0 && options.closed_loop_ratio <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("closed_loop_ratio = ", options.closed_loop_ratio, "; need [0, 1]"));
  }
  if (!(options.gradient_clip_norm >= 0) || !std::isfinite(options.gradient_clip_norm)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "gradient_clip_norm = ", options.gradient_clip_norm, "; need >= 0 (0: no clipping)"));
  }
  const ClosedLoopLayout layout(kind, spec);
  const size_t a_layers = kind == ModelKind::kSi ? spec.layers.size() : 0;
  if (state.weights.size() != layout.total() || state.a.size() != a_layers ||
      state.weights_adam.size() != layout.total() ||
      state.a_adam.size() != AdaptationSize(kind, spec, S)) {
    return absl::InvalidArgumentError("training state does not fit the architecture and data");
  }
  for (size_t l = 0; l < a_layers; ++l) {
    if (state.a[l].rows() != S || state.a[l].cols() != 2 * spec.layers[l].z_units) {
      return absl::InvalidArgumentError(
          absl::StrCat("A of layer ", l + 1, " is ", state.a[l].rows(), " x ", state.a[l].cols(),
                       "; need ", S, " x ", 2 * spec.layers[l].z_units));
    }
  }

  // A restored state continues with the configured optimiser settings.
  state.weights_adam.set_options(MakeAdamOptions(options));
  state.a_adam.set_options(MakeAdamOptions(options));
  std::unique_ptr<ClosedLoopTrainer> t(
      new ClosedLoopTrainer(kind, spec, options, std::move(state), S));
  const int threads = options.threads > 0 ? options.threads : ThreadPool::HardwareThreads();
  t->pool_ = std::make_unique<ThreadPool>(std::min(threads, options.batch_shards));
  t->weight_grad_.setZero(t->layout_.total());
  for (size_t l = 0; l < a_layers; ++l)
    t->a_grad_.push_back(MatR<float>::Zero(S, 2 * spec.layers[l].z_units));
  for (int s = 0; s < options.batch_shards; ++s) {
    Shard shard;
    const ShardRange range = ShardOf(s, options.batch_shards, S);
    shard.first = range.first;
    SetTrainingInputs(kind, t->spec_, options.closed_loop_ratio, targets, range.first, range.rows,
                      &shard.inputs);
    for (size_t l = 0; l < a_layers; ++l)
      shard.a_grad.emplace_back(2 * spec.layers[l].z_units, range.rows);
    shard.kernel =
        std::make_unique<ClosedLoopKernel<float>>(kind, t->spec_, t->layout_, range.rows);
    shard.weight_grad.resize(t->layout_.total());
    t->shards_.push_back(std::move(shard));
  }
  return t;
}

std::optional<EpochLoss> ClosedLoopTrainer::Pass(bool train, const std::atomic<bool>* stop) {
  const int T = spec_.timesteps, L = spec_.num_layers();
  const bool si = kind_ == ModelKind::kSi;
  const uint64_t epoch = static_cast<uint64_t>(state_.epoch);
  fused_.Compute(kind_, spec_, layout_, state_.weights.data());

  pool_->ParallelFor(static_cast<int>(shards_.size()), [&](int s) {
    Shard& shard = shards_[s];
    ClosedLoopInputs<float>& in = shard.inputs;
    if (si) {
      for (int l = 0; l < L; ++l)
        in.a[l] = state_.a[l].middleRows(shard.first, in.rows).transpose();
    }
    SetEpochDraws(kind_, spec_, options_, shard.first, sequences_, epoch, train, &in);
    in.stop = stop;
    shard.kernel->Forward(state_.weights.data(), fused_, in);
    if (!train) return;
    shard.weight_grad.setZero();
    shard.kernel->Backward(state_.weights.data(), fused_, in, shard.weight_grad.data(),
                           si ? &shard.a_grad : nullptr);
  });
  if (StopRequested(stop)) return std::nullopt;  // nothing is updated yet

  EpochLoss loss;
  loss.epoch = state_.epoch;
  loss.complexity.assign(si ? L : 0, 0.0);
  for (const Shard& shard : shards_) {  // fixed order: the sum does not depend on threads
    loss.reconstruction += shard.kernel->loss().reconstruction / T;
    for (int l = 0; si && l < L; ++l) loss.complexity[l] -= shard.kernel->loss().complexity[l] / T;
  }
  if (!train) return loss;

  weight_grad_.setZero();
  for (const Shard& shard : shards_) weight_grad_ += shard.weight_grad;
  std::vector<std::pair<float*, Eigen::Index>> groups = {
      {weight_grad_.data(), weight_grad_.size()}};
  if (si) {
    for (const Shard& shard : shards_) {
      for (int l = 0; l < L; ++l)
        a_grad_[l].middleRows(shard.first, shard.inputs.rows) = shard.a_grad[l].transpose();
    }
    for (int l = 0; l < L; ++l) groups.emplace_back(a_grad_[l].data(), a_grad_[l].size());
  }
  last_norm_ = ClipByGlobalNorm(options_.gradient_clip_norm, groups);
  state_.weights_adam.Step(state_.weights.data(), weight_grad_.data());
  if (si) {
    const float a_step = state_.a_adam.BeginStep();
    int offset = 0;
    for (int l = 0; l < L; ++l) {
      const int n = static_cast<int>(state_.a[l].size());
      state_.a_adam.Update(state_.a[l].data(), a_grad_[l].data(), offset, n, a_step);
      offset += n;
    }
  }
  ++state_.epoch;
  return loss;
}

}  // namespace glean::models
