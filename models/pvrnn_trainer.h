// Training a PV-RNN by maximising the ELBO (docs/numerics.md sec. 3-4): every epoch is one
// full-batch step over all sequences, with error-signal dropout and fresh posterior noise. The
// training API (options, state, EpochTrainer) is training.h.
#ifndef GLEAN_MODELS_PVRNN_TRAINER_H_
#define GLEAN_MODELS_PVRNN_TRAINER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "base/thread_pool.h"
#include "models/network_spec.h"
#include "models/pvrnn_kernel.h"
#include "models/training.h"

namespace glean::models {

// Glorot-normal kernels (truncated at two standard deviations, TF >= 1.13), zero biases and
// zero A, all from `seed`.
TrainingState InitialState(const NetworkSpec& spec, int sequences, const TrainOptions& options);

// Owns the state and the per-shard workspaces; not thread-safe (one caller drives it).
class PvrnnTrainer : public EpochTrainer {
 public:
  // `targets`: per sequence, the encoded [T, C] training sequence. Takes `state` as the start
  // (a fresh InitialState or a restored checkpoint); checks that its shapes fit.
  static absl::StatusOr<std::unique_ptr<PvrnnTrainer>> Create(
      const NetworkSpec& spec, const TrainOptions& options,
      const std::vector<MatR<double>>& targets, TrainingState state);

  const TrainingState& state() const override { return state_; }
  const NetworkSpec& spec() const { return spec_; }
  int sequences() const { return sequences_; }

 private:
  PvrnnTrainer(const NetworkSpec& spec, const TrainOptions& options, TrainingState state,
               int sequences);
  std::optional<EpochLoss> Pass(bool train, const std::atomic<bool>* stop) override;
  // The Adam step of A from the shards' gradients of the last training pass.
  void StepAdaptation();

  struct Shard {
    int first = 0;  // first sequence
    ShardInputs<float> inputs;
    std::unique_ptr<PvrnnKernel<float>> kernel;
    // Eigen-allocated (64-byte aligned) so that Eigen's alignment-dependent loops run the
    // same way in every run.
    VecX<float> weight_grad;
    std::vector<MatR<float>> a_grad;
    std::vector<MatR<float>> a_rows;  // one step's A gradient as [B, 2Z] rows
  };

  NetworkSpec spec_;
  ParamLayout layout_;
  TrainOptions options_;
  TrainingState state_;
  int sequences_;
  std::vector<Shard> shards_;
  FusedWeights<float> fused_;
  std::unique_ptr<ThreadPool> pool_;
  VecX<float> weight_grad_;
};

}  // namespace glean::models

#endif  // GLEAN_MODELS_PVRNN_TRAINER_H_
