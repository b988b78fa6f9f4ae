// The training API for any model kind: its options, the state a checkpoint holds, the losses of
// an epoch and the EpochTrainer interface that glean train drives, with the PV-RNN's trainer
// (pvrnn_trainer.h) for GLean and AutoregressiveTrainer (autoregressive_trainer.h) for FM and SI
// behind it, both on the one epoch loop of train_loop.h.
#ifndef GLEAN_MODELS_TRAINING_H_
#define GLEAN_MODELS_TRAINING_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "models/adam.h"
#include "models/eigen_types.h"
#include "models/network_spec.h"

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
  // FM and SI only (autoregressive_trainer.h): the weight of the network's own prediction in its
  // next sensory input, r in X = r predicted + (1 - r) ground truth (the paper's 0.9).
  double closed_loop_ratio = 0.9;
  // The global gradient norm above which every gradient is scaled down (train_loop.h; 0: no
  // clipping, as the reference PV-RNN; the paper's SI: 50). Training configs give it for FM and
  // SI only.
  double gradient_clip_norm = 0;
};

// Everything that a checkpoint holds: the trainable variables and Adam's state.
struct TrainingState {
  int64_t epoch = 0;
  VecX<float> weights;         // flat, ParamLayout order (FM, SI: AutoregressiveLayout order)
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

// What drives training epoch by epoch, whatever the model kind (the PV-RNN's PvrnnTrainer,
// FM's and SI's AutoregressiveTrainer); CreateTrainer below makes the one a config asks for. Owned
// by its caller; implementations are not thread-safe (one caller drives them).
class EpochTrainer {
 public:
  virtual ~EpochTrainer() = default;
  // One epoch: forward, BPTT and an Adam step. Returns the loss before the step.
  EpochLoss RunEpoch() { return *Pass(true, nullptr); }
  // As RunEpoch, but once `stop` is set (checked between BPTT steps) the epoch ends early: then
  // nullopt, and the state is as it was before the epoch, so a checkpoint of it resumes exactly.
  std::optional<EpochLoss> RunEpochUnlessStopped(const std::atomic<bool>& stop) {
    return Pass(true, &stop);
  }
  // The loss without dropout (the reference's test form) at the current weights.
  EpochLoss Evaluate() { return *Pass(false, nullptr); }
  virtual const TrainingState& state() const = 0;

 protected:
  // One pass over every sequence: with `train` with dropout and then an update, else neither.
  // nullopt when `stop` (nullptr: never) was set before the update; the state is then untouched.
  virtual std::optional<EpochLoss> Pass(bool train, const std::atomic<bool>* stop) = 0;
};

// What the training loop checks first (TrainLoop::Create): at least one training sequence, each
// T x C (encoded); learning_rate > 0; dropout in [0, 1); batch_shards in 1..sequences. The error
// names the field and the value.
absl::Status CheckTrainingInputs(const NetworkSpec& spec, const TrainOptions& options,
                                 const std::vector<MatR<double>>& targets);

// The Adam settings of a training run: its learning rate, and epsilon as configured or
// learning_rate / 10 (the reference's).
AdamOptions MakeAdamOptions(const TrainOptions& options);

// Glorot-normal kernels (TF's glorot_normal, truncated at two standard deviations, TF >= 1.13)
// and zero biases, drawn from `seed`, for the tensors of `slots` (a layout's, `total` weights);
// a tensor is a kernel when its name starts with 'W'.
VecX<float> GlorotNormalWeights(const std::vector<TensorSlot>& slots, int total, uint64_t seed);

// The fresh training state of a model of `kind`.
TrainingState InitialStateFor(ModelKind kind, const NetworkSpec& spec, int sequences,
                              const TrainOptions& options);

// The trainer of a model of `kind`, starting from `state`; errors as the trainers' Create.
absl::StatusOr<std::unique_ptr<EpochTrainer>> CreateTrainer(
    ModelKind kind, const NetworkSpec& spec, const TrainOptions& options,
    const std::vector<MatR<double>>& targets, TrainingState state);

}  // namespace glean::models

#endif  // GLEAN_MODELS_TRAINING_H_
