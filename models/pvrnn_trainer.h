// Training a PV-RNN by maximising the ELBO (docs/numerics.md sec. 3-4): every epoch is one
// full-batch step over all sequences, with error-signal dropout and fresh posterior noise. The
// training API (options, state, EpochTrainer) is training.h; the epoch loop is train_loop.h.
#ifndef GLEAN_MODELS_PVRNN_TRAINER_H_
#define GLEAN_MODELS_PVRNN_TRAINER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "base/thread_pool.h"
#include "models/network_spec.h"
#include "models/pvrnn_kernel.h"
#include "models/train_loop.h"
#include "models/training.h"

namespace glean::models {

// Glorot-normal kernels (truncated at two standard deviations, TF >= 1.13), zero biases and
// zero A, all from `seed`.
TrainingState InitialState(const NetworkSpec& spec, int sequences, const TrainOptions& options);

// Owns the training loop and, as its family, the per-shard workspaces and the A step; not
// thread-safe (one caller drives it).
class PvrnnTrainer : public EpochTrainer, private TrainFamily {
 public:
  // `targets`: per sequence, the encoded [T, C] training sequence. Takes `state` as the start
  // (a fresh InitialState or a restored checkpoint); checks that its shapes fit.
  static absl::StatusOr<std::unique_ptr<PvrnnTrainer>> Create(
      const NetworkSpec& spec, const TrainOptions& options,
      const std::vector<MatR<double>>& targets, TrainingState state);

  const TrainingState& state() const override { return loop_->state(); }
  const NetworkSpec& spec() const { return spec_; }
  int sequences() const { return sequences_; }

 private:
  PvrnnTrainer(const NetworkSpec& spec, const TrainOptions& options, int sequences);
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
    int first = 0;  // first sequence
    ShardInputs<float> inputs;
    std::unique_ptr<PvrnnKernel<float>> kernel;
    std::vector<MatR<float>> a_grad;
    std::vector<MatR<float>> a_rows;  // one step's A gradient as [B, 2Z] rows
  };

  NetworkSpec spec_;
  ParamLayout layout_;
  TrainOptions options_;
  int sequences_;
  std::vector<Shard> shards_;
  FusedWeights<float> fused_;
  std::unique_ptr<TrainLoop> loop_;
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_PVRNN_TRAINER_H_
