// Training the baseline models FM and SI (the paper's sec. 3.3): every epoch is one full-batch
// step over all sequences in the partially closed loop of autoregressive_kernel.h, each sensory
// input X = r Y + (1 - r) ground truth in the encoded space (r = TrainOptions::closed_loop_ratio,
// the paper's 0.9; FM's motor inputs are the demonstrated ones), the reconstruction loss of the
// PV-RNN (docs/numerics.md sec. 3.1: KL of the softmax outputs with clipping, / C, error-signal
// dropout when configured), for SI plus the weighted KL of the initial latent, and TF1-form Adam
// (sec. 4) on the weights and, for SI, on the per-sequence A of the initial latent. With
// gradient_clip_norm > 0 the epoch loop (train_loop.h) scales every gradient (weights and A
// together) by clip / max(global norm, clip), as TF's clip_by_global_norm.
#ifndef GLEAN_MODELS_AUTOREGRESSIVE_TRAINER_H_
#define GLEAN_MODELS_AUTOREGRESSIVE_TRAINER_H_

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "base/thread_pool.h"
#include "models/autoregressive_kernel.h"
#include "models/network_spec.h"
#include "models/train_loop.h"
#include "models/training.h"

namespace glean::models {

// Glorot-normal kernels (as the PV-RNN's InitialState), zero biases and, for SI, zero A
// ([sequences, 2 Z_l] per layer), all from `seed`. REQUIRES: kind is kFm or kSi.
TrainingState AutoregressiveInitialState(ModelKind kind, const NetworkSpec& spec, int sequences,
                                         const TrainOptions& options);

// The epoch-independent inputs of the sequences [first, first + rows): the targets of every step
// (FM: frame s + 1, SI: frame s) and the inputs. FM: frame 0 whole at s = 0; then the motor dims
// (those a goal does not give) of frame s as they are (feedback 0: the forward model is
// conditioned on its motor commands, as its plans set them) and the sensory dims blended,
// (1 - r) frame s + r Y_{s-1}. SI: 0 at s = 0, then every dim (1 - r) frame s - 1 + r Y_{s-1}.
// SI's A and noise get their shapes. `targets` per sequence the encoded [T, C] sequence.
template <typename S>
void SetTrainingInputs(ModelKind kind, const NetworkSpec& spec, double closed_loop_ratio,
                       const std::vector<MatR<double>>& targets, int first, int rows,
                       AutoregressiveInputs<S>* in);

// The draws of one epoch for those rows of `total`: the frame weights (1 / C, error-signal
// dropout when training) and SI's posterior noise.
template <typename S>
void SetEpochDraws(ModelKind kind, const NetworkSpec& spec, const TrainOptions& options, int first,
                   int total, uint64_t epoch, bool train, AutoregressiveInputs<S>* in);

// Owns the training loop and, as its family, the per-shard workspaces and SI's A step; not
// thread-safe (one caller drives it).
class AutoregressiveTrainer : public EpochTrainer, private TrainFamily {
 public:
  // `targets`: per sequence, the encoded [T, C] training sequence. Takes `state` as the start (a
  // fresh AutoregressiveInitialState or a restored checkpoint); checks that its shapes fit.
  static absl::StatusOr<std::unique_ptr<AutoregressiveTrainer>> Create(
      ModelKind kind, const NetworkSpec& spec, const TrainOptions& options,
      const std::vector<MatR<double>>& targets, TrainingState state);

  const TrainingState& state() const override { return loop_->state(); }

  // Of the last RunEpoch: the global gradient norm before clipping, and the gradients Adam got
  // (after clipping): the weights (flat) and, for SI, A per layer [sequences, 2 Z_l].
  double last_gradient_norm() const { return loop_->last_gradient_norm(); }
  const VecX<float>& weight_gradient() const { return loop_->weight_gradient(); }
  const std::vector<MatR<float>>& a_gradient() const { return a_grad_; }

 private:
  AutoregressiveTrainer(ModelKind kind, const NetworkSpec& spec, const TrainOptions& options,
                        int sequences);
  std::optional<EpochLoss> Pass(bool train, const std::atomic<bool>* stop) override {
    return loop_->Pass(train, stop);
  }

  // TrainFamily.
  const WeightLayout& layout() const override { return layout_; }
  std::vector<AdaptationShape> adaptation_shapes() const override;
  void AddShard(ShardRange range, const std::vector<MatR<double>>& targets) override;
  void BeginPass(const TrainingState& state) override;
  void RunShard(int s, const TrainingState& state, bool train, const std::atomic<bool>* stop,
                float* weight_grad) override;
  const ShardLoss<float>& shard_loss(int s) const override { return shards_[s].kernel->loss(); }
  void AdaptationGradients(std::vector<GradientGroup>* groups) override;
  void StepAdaptation(ThreadPool* pool, TrainingState* state) override;

  struct Shard {
    int first = 0;
    AutoregressiveInputs<float> inputs;
    std::unique_ptr<AutoregressiveKernel<float>> kernel;
    std::vector<MatR<float>> a_grad;  // SI, per layer [2Z, B]
  };

  ModelKind kind_;
  NetworkSpec spec_;
  AutoregressiveLayout layout_;
  TrainOptions options_;
  int sequences_;
  std::vector<Shard> shards_;
  AutoregressiveFused<float> fused_;
  // SI: every shard's A gradients gathered, per layer [sequences, 2 Z_l], so that the clip and
  // the A step see one matrix per layer.
  std::vector<MatR<float>> a_grad_;
  std::unique_ptr<TrainLoop> loop_;
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_AUTOREGRESSIVE_TRAINER_H_
