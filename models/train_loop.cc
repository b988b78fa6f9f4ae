#include "models/train_loop.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "models/stop_flag.h"

namespace glean::models {
namespace {

int AdaptationSize(const std::vector<AdaptationShape>& a) {
  int n = 0;
  for (const AdaptationShape& s : a) n += s.rows * s.cols;
  return n;
}

absl::Status CheckState(const TrainingState& state, int weights,
                        const std::vector<AdaptationShape>& a) {
  if (state.weights.size() != weights || state.a.size() != a.size() ||
      state.weights_adam.size() != weights || state.a_adam.size() != AdaptationSize(a)) {
    return absl::InvalidArgumentError("training state does not fit the architecture and data");
  }
  for (size_t l = 0; l < a.size(); ++l) {
    if (state.a[l].rows() != a[l].rows || state.a[l].cols() != a[l].cols) {
      return absl::InvalidArgumentError(absl::StrCat("A of layer ", l + 1, " is ",
                                                     state.a[l].rows(), " x ", state.a[l].cols(),
                                                     "; need ", a[l].rows, " x ", a[l].cols));
    }
  }
  return absl::OkStatus();
}

}  // namespace

TrainingState FreshTrainingState(const WeightLayout& layout, const std::vector<AdaptationShape>& a,
                                 const TrainOptions& options) {
  TrainingState state;
  state.weights = GlorotNormalWeights(layout.slots(), layout.total(), options.seed);
  for (const AdaptationShape& s : a) state.a.push_back(MatR<float>::Zero(s.rows, s.cols));
  const AdamOptions adam = MakeAdamOptions(options);
  state.weights_adam = Adam<float>(layout.total(), adam);
  state.a_adam = Adam<float>(AdaptationSize(a), adam);
  return state;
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

template double ClipByGlobalNorm<float>(double,
                                        const std::vector<std::pair<float*, Eigen::Index>>&);
template double ClipByGlobalNorm<double>(double,
                                         const std::vector<std::pair<double*, Eigen::Index>>&);

TrainLoop::TrainLoop(TrainFamily* family, int timesteps, const TrainOptions& options,
                     GradientNorm norm, TrainingState state)
    : family_(family),
      timesteps_(timesteps),
      clip_(options.gradient_clip_norm),
      norm_(norm),
      state_(std::move(state)) {}

absl::StatusOr<std::unique_ptr<TrainLoop>> TrainLoop::Create(
    TrainFamily* family, const NetworkSpec& spec, const TrainOptions& options, GradientNorm norm,
    const std::vector<MatR<double>>& targets, TrainingState state) {
  GLEAN_RETURN_IF_ERROR(CheckTrainingInputs(spec, options, targets));
  if (!(options.gradient_clip_norm >= 0) || !std::isfinite(options.gradient_clip_norm)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "gradient_clip_norm = ", options.gradient_clip_norm, "; need >= 0 (0: no clipping)"));
  }
  const int weights = family->layout().total();
  GLEAN_RETURN_IF_ERROR(CheckState(state, weights, family->adaptation_shapes()));

  state.weights_adam.set_options(MakeAdamOptions(options));
  state.a_adam.set_options(MakeAdamOptions(options));
  std::unique_ptr<TrainLoop> loop(
      new TrainLoop(family, spec.timesteps, options, norm, std::move(state)));
  const int threads = options.threads > 0 ? options.threads : ThreadPool::HardwareThreads();
  loop->pool_ = std::make_unique<ThreadPool>(std::min(threads, options.batch_shards));
  loop->weight_grad_.setZero(weights);
  const int sequences = static_cast<int>(targets.size());
  for (int s = 0; s < options.batch_shards; ++s) {
    family->AddShard(ShardOf(s, options.batch_shards, sequences), targets);
    loop->shard_weight_grad_.emplace_back(weights);
  }
  return loop;
}

std::optional<EpochLoss> TrainLoop::Pass(bool train, const std::atomic<bool>* stop) {
  family_->BeginPass(state_);
  pool_->ParallelFor(static_cast<int>(shard_weight_grad_.size()), [&](int s) {
    VecX<float>& grad = shard_weight_grad_[s];
    if (train) grad.setZero();
    family_->RunShard(s, state_, train, stop, grad.data());
  });
  // The updates wait for every shard's gradients, so that a stop leaves the state untouched.
  if (StopRequested(stop)) return std::nullopt;
  EpochLoss loss = SumLoss();
  if (train) Update();
  return loss;
}

EpochLoss TrainLoop::SumLoss() const {
  EpochLoss loss;
  loss.epoch = state_.epoch;
  const int layers = static_cast<int>(state_.a.size());  // one complexity term per layer with A
  const int T = timesteps_;
  loss.complexity.assign(layers, 0.0);
  for (int s = 0; s < static_cast<int>(shard_weight_grad_.size()); ++s) {
    // Fixed order: the sum does not depend on the threads.
    const ShardLoss<float>& shard = family_->shard_loss(s);
    loss.reconstruction += shard.reconstruction / T;
    for (int l = 0; l < layers; ++l) loss.complexity[l] -= shard.complexity[l] / T;
  }
  return loss;
}

void TrainLoop::Update() {
  weight_grad_.setZero();
  for (const VecX<float>& grad : shard_weight_grad_) weight_grad_ += grad;  // fixed order
  groups_.assign(1, {weight_grad_.data(), weight_grad_.size()});
  family_->AdaptationGradients(&groups_);
  if (clip_ > 0 || norm_ == GradientNorm::kAlways) last_norm_ = ClipByGlobalNorm(clip_, groups_);
  state_.weights_adam.Step(state_.weights.data(), weight_grad_.data());
  family_->StepAdaptation(pool_.get(), &state_);
  ++state_.epoch;
}

}  // namespace glean::models
