#include "models/training.h"

#include <utility>

#include "models/closed_loop_trainer.h"

namespace glean::models {

TrainingState InitialStateFor(ModelKind kind, const NetworkSpec& spec, int sequences,
                              const TrainOptions& options) {
  if (kind == ModelKind::kGlean) return InitialState(spec, sequences, options);
  return ClosedLoopInitialState(kind, spec, sequences, options);
}

absl::StatusOr<std::unique_ptr<EpochTrainer>> CreateTrainer(
    ModelKind kind, const NetworkSpec& spec, const TrainOptions& options,
    const std::vector<MatR<double>>& targets, TrainingState state) {
  if (kind == ModelKind::kGlean) {
    auto t = Trainer::Create(spec, options, targets, std::move(state));
    if (!t.ok()) return t.status();
    return std::unique_ptr<EpochTrainer>(*std::move(t));
  }
  auto t = ClosedLoopTrainer::Create(kind, spec, options, targets, std::move(state));
  if (!t.ok()) return t.status();
  return std::unique_ptr<EpochTrainer>(*std::move(t));
}

}  // namespace glean::models
