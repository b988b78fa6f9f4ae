// Training any model kind: the PV-RNN's Trainer (trainer.h) for GLean, ClosedLoopTrainer
// (closed_loop_trainer.h) for FM and SI, behind the EpochTrainer interface that glean train
// drives.
#ifndef GLEAN_MODELS_TRAINING_H_
#define GLEAN_MODELS_TRAINING_H_

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "models/network_spec.h"
#include "models/trainer.h"

namespace glean::models {

// The fresh training state of a model of `kind`.
TrainingState InitialStateFor(ModelKind kind, const NetworkSpec& spec, int sequences,
                              const TrainOptions& options);

// The trainer of a model of `kind`, starting from `state`; errors as the trainers' Create.
absl::StatusOr<std::unique_ptr<EpochTrainer>> CreateTrainer(
    ModelKind kind, const NetworkSpec& spec, const TrainOptions& options,
    const std::vector<MatR<double>>& targets, TrainingState state);

}  // namespace glean::models

#endif  // GLEAN_MODELS_TRAINING_H_
