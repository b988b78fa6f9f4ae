// The one epoch loop behind training every model family: the sequences split over fixed shards
// run on a thread pool, each shard's forward and backward pass, the stop check before any update,
// the loss and the weight gradients summed over the shards in a fixed order, clipping by the
// global norm, and Adam on the weights. A family (the PV-RNN's PvrnnTrainer, FM's and SI's
// AutoregressiveTrainer) brings its shards' passes and its adaptation variables A as a TrainFamily.
#ifndef GLEAN_MODELS_TRAIN_LOOP_H_
#define GLEAN_MODELS_TRAIN_LOOP_H_

#include <atomic>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "base/thread_pool.h"
#include "models/eigen_types.h"
#include "models/kernel_shards.h"
#include "models/network_spec.h"
#include "models/training.h"

namespace glean::models {

// A flat run of gradient values: (first value, count).
using GradientGroup = std::pair<float*, Eigen::Index>;

// A layer's adaptation variables A as a TrainingState holds them: [rows, cols].
struct AdaptationShape {
  int rows, cols;
};

// Glorot-normal weights of `layout` (GlorotNormalWeights with options.seed), zero A of `a`
// (per layer) and fresh Adam states for both.
TrainingState FreshTrainingState(const WeightLayout& layout, const std::vector<AdaptationShape>& a,
                                 const TrainOptions& options);

// Scales every group (pointer, size) by clip / max(norm, clip) when clip > 0; returns the global
// L2 norm before scaling (accumulated in double, in group order).
template <typename S>
double ClipByGlobalNorm(double clip, const std::vector<std::pair<S*, Eigen::Index>>& groups);

// A model family's side of the loop: its shards' workspaces and passes, and its A. Driven by one
// TrainLoop; RunShard runs on the loop's threads, one call per shard at a time.
class TrainFamily {
 public:
  virtual ~TrainFamily() = default;
  virtual const WeightLayout& layout() const = 0;
  // Per layer with A (each has a complexity term), A's shape. None for FM.
  virtual std::vector<AdaptationShape> adaptation_shapes() const = 0;
  // Adds the next shard: the sequences `range` of `targets` (checked by CheckTrainingInputs).
  virtual void AddShard(ShardRange range, const std::vector<MatR<double>>& targets) = 0;
  // Before the shards of a pass run: what they share (the weights' fused products).
  virtual void BeginPass(const TrainingState& state) = 0;
  // Shard s's forward pass at `state` with the draws of its epoch and, with `train`, dropout and
  // the backward pass, adding the weight gradients to `weight_grad` (the layout's size, zeroed).
  // Once `stop` is set it may end early; its results are then unusable.
  virtual void RunShard(int s, const TrainingState& state, bool train,
                        const std::atomic<bool>* stop, float* weight_grad) = 0;
  virtual const ShardLoss<float>& shard_loss(int s) const = 0;
  // After a training pass: appends A's gradients, as StepAdaptation will read them, to `groups`.
  virtual void AdaptationGradients(std::vector<GradientGroup>* groups) = 0;
  // The Adam step of A (state->a, state->a_adam) from those gradients.
  virtual void StepAdaptation(ThreadPool* pool, TrainingState* state) = 0;
};

// Whether an epoch computes the global gradient norm when it does not clip (gradient_clip_norm
// 0): FM and SI report it; the PV-RNN skips that pass over its gradients.
enum class GradientNorm { kWhenClipping, kAlways };

// Owns the state, the pool and the shards' weight gradients; the family must outlive it. Not
// thread-safe (one caller drives it).
class TrainLoop {
 public:
  // Checks what every family's trainer checks: the inputs (CheckTrainingInputs),
  // gradient_clip_norm >= 0, and that `state` fits the family's weights and A. Then makes the
  // pool and the shards; a restored `state` continues with the configured Adam settings.
  static absl::StatusOr<std::unique_ptr<TrainLoop>> Create(
      TrainFamily* family, const NetworkSpec& spec, const TrainOptions& options, GradientNorm norm,
      const std::vector<MatR<double>>& targets, TrainingState state);

  // One pass over every sequence (EpochTrainer's Pass): with `train` then an update. nullopt,
  // with the state untouched, when `stop` was set before the update.
  std::optional<EpochLoss> Pass(bool train, const std::atomic<bool>* stop);

  const TrainingState& state() const { return state_; }
  // Of the last training pass: the global gradient norm before clipping (0 when not computed)
  // and the weight gradient Adam got.
  double last_gradient_norm() const { return last_norm_; }
  const VecX<float>& weight_gradient() const { return weight_grad_; }

 private:
  TrainLoop(TrainFamily* family, int timesteps, const TrainOptions& options, GradientNorm norm,
            TrainingState state);
  EpochLoss SumLoss() const;
  void Update();

  TrainFamily* family_;
  int timesteps_;
  double clip_;
  GradientNorm norm_;
  TrainingState state_;
  std::unique_ptr<ThreadPool> pool_;
  // Eigen-allocated (64-byte aligned) so that Eigen's alignment-dependent loops run the same way
  // in every run.
  std::vector<VecX<float>> shard_weight_grad_;
  VecX<float> weight_grad_;
  std::vector<GradientGroup> groups_;
  double last_norm_ = 0;
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_TRAIN_LOOP_H_
