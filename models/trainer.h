// Training a PV-RNN by maximising the ELBO (pvrnn-reference.md sec. 3-4): every epoch is one
// full-batch step over all sequences, with error-signal dropout and fresh posterior noise.
#ifndef GLEAN_MODELS_TRAINER_H_
#define GLEAN_MODELS_TRAINER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "base/thread_pool.h"
#include "models/adam.h"
#include "models/network_spec.h"
#include "models/pvrnn_kernel.h"

namespace glean::models {

struct TrainOptions {
  double learning_rate = 0.001;
  double adam_epsilon = 0;  // 0: learning_rate / 10
  double dropout = 0.5;  // probability that a frame's error is dropped; survivors scale by 1/(1-p)
  // GLean only: frame 0's reconstruction error counts this many times in training (the
  // reference: 1). Evaluate() reports the reference's unweighted test form.
  double initial_frame_weight = 1;
  uint64_t seed = 0;
  int batch_shards = 2;  // fixed split of the batch; results do not depend on `threads`
  int threads = 0;       // 0: the hardware threads
  // FM and SI only (closed_loop_trainer.h): the weight of the network's own prediction in its
  // next sensory input, r in X = r predicted + (1 - r) ground truth (the paper's 0.9), and the
  // global gradient norm above which gradients are scaled down (0: no clipping; the paper's SI:
  // 50).
  double closed_loop_ratio = 0.9;
  double gradient_clip_norm = 0;
};

// Everything that a checkpoint holds: the trainable variables and Adam's state.
struct TrainingState {
  int64_t epoch = 0;
  VecX<float> weights;         // flat, ParamLayout order (FM, SI: ClosedLoopLayout order)
  std::vector<MatR<float>> a;  // per layer [T * sequences, 2 Z_l], row k * sequences + n
                               // (SI: [sequences, 2 Z_l], the initial latent; FM: none)
  Adam<float> weights_adam;
  Adam<float> a_adam;  // over all layers' A, concatenated in layer order
};

// Losses of one epoch, as the reference prints them: sums over sequences divided by T.
struct EpochLoss {
  int64_t epoch = 0;
  double reconstruction = 0;       // REC / T
  std::vector<double> complexity;  // per layer -REG_l / T (weighted, >= 0)
  double total() const;
};

// Glorot-normal kernels (truncated at two standard deviations, TF >= 1.13), zero biases and
// zero A, all from `seed`.
TrainingState InitialState(const NetworkSpec& spec, int sequences, const TrainOptions& options);

// What drives training epoch by epoch, whatever the model kind (the PV-RNN's Trainer below,
// FM's and SI's ClosedLoopTrainer); training.h makes the one a config asks for. Owned by its
// caller; implementations are not thread-safe (one caller drives them).
class EpochTrainer {
 public:
  virtual ~EpochTrainer() = default;
  // One epoch: forward, BPTT and an Adam step. Returns the loss before the step.
  virtual EpochLoss RunEpoch() = 0;
  // The loss without dropout at the current weights.
  virtual EpochLoss Evaluate() = 0;
  virtual const TrainingState& state() const = 0;
};

// Owns the state and the per-shard workspaces; not thread-safe (one caller drives it).
class Trainer : public EpochTrainer {
 public:
  // `targets`: per sequence, the encoded [T, C] training sequence. Takes `state` as the start
  // (a fresh InitialState or a restored checkpoint); checks that its shapes fit.
  static absl::StatusOr<std::unique_ptr<Trainer>> Create(const NetworkSpec& spec,
                                                         const TrainOptions& options,
                                                         const std::vector<MatR<double>>& targets,
                                                         TrainingState state);

  // One epoch: forward, BPTT and an Adam step. Returns the loss before the step.
  EpochLoss RunEpoch() override;

  // The loss without dropout (the reference's test form) at the current weights.
  EpochLoss Evaluate() override;

  const TrainingState& state() const override { return state_; }
  const NetworkSpec& spec() const { return spec_; }
  int sequences() const { return sequences_; }

 private:
  Trainer(const NetworkSpec& spec, const TrainOptions& options, TrainingState state, int sequences);
  EpochLoss Pass(bool train);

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

#endif  // GLEAN_MODELS_TRAINER_H_
