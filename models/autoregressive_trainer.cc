#include "models/autoregressive_trainer.h"

#include <memory>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "models/noise.h"

namespace glean::models {
namespace {

// SI, per layer, the initial latent's A: [sequences, 2 Z_l]; FM none.
std::vector<AdaptationShape> AutoregressiveAdaptationShapes(ModelKind kind, const NetworkSpec& spec,
                                                            int sequences) {
  std::vector<AdaptationShape> shapes;
  if (kind != ModelKind::kSi) return shapes;
  for (const LayerSpec& l : spec.layers) shapes.push_back({sequences, 2 * l.z_units});
  return shapes;
}

}  // namespace

TrainingState AutoregressiveInitialState(ModelKind kind, const NetworkSpec& spec, int sequences,
                                         const TrainOptions& options) {
  return FreshTrainingState(AutoregressiveLayout(kind, spec),
                            AutoregressiveAdaptationShapes(kind, spec, sequences), options);
}

template <typename S>
void SetTrainingInputs(ModelKind kind, const NetworkSpec& spec, double closed_loop_ratio,
                       const std::vector<MatR<double>>& targets, int first, int rows,
                       AutoregressiveInputs<S>* in) {
  const int steps = AutoregressiveSteps(kind, spec), C = spec.codec.channels();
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
        SetAutoregressiveTarget(in, c, col, static_cast<S>(t));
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
                   int total, uint64_t epoch, bool train, AutoregressiveInputs<S>* in) {
  const int steps = AutoregressiveSteps(kind, spec), B = in->rows;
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

template void SetTrainingInputs<float>(ModelKind, const NetworkSpec&, double,
                                       const std::vector<MatR<double>>&, int, int,
                                       AutoregressiveInputs<float>*);
template void SetTrainingInputs<double>(ModelKind, const NetworkSpec&, double,
                                        const std::vector<MatR<double>>&, int, int,
                                        AutoregressiveInputs<double>*);
template void SetEpochDraws<float>(ModelKind, const NetworkSpec&, const TrainOptions&, int, int,
                                   uint64_t, bool, AutoregressiveInputs<float>*);
template void SetEpochDraws<double>(ModelKind, const NetworkSpec&, const TrainOptions&, int, int,
                                    uint64_t, bool, AutoregressiveInputs<double>*);

AutoregressiveTrainer::AutoregressiveTrainer(ModelKind kind, const NetworkSpec& spec,
                                             const TrainOptions& options, int sequences)
    : kind_(kind), spec_(spec), layout_(kind, spec_), options_(options), sequences_(sequences) {
  for (const AdaptationShape& a : AutoregressiveAdaptationShapes(kind, spec, sequences))
    a_grad_.push_back(MatR<float>::Zero(a.rows, a.cols));
}

absl::StatusOr<std::unique_ptr<AutoregressiveTrainer>> AutoregressiveTrainer::Create(
    ModelKind kind, const NetworkSpec& spec, const TrainOptions& options,
    const std::vector<MatR<double>>& targets, TrainingState state) {
  if (kind == ModelKind::kGlean) {
    return absl::InvalidArgumentError("AutoregressiveTrainer trains fm and si models, not glean");
  }
  GLEAN_RETURN_IF_ERROR(spec.Validate(kind));
  if (!(options.closed_loop_ratio >= 0 && options.closed_loop_ratio <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("closed_loop_ratio = ", options.closed_loop_ratio, "; need [0, 1]"));
  }
  std::unique_ptr<AutoregressiveTrainer> t(
      new AutoregressiveTrainer(kind, spec, options, static_cast<int>(targets.size())));
  GLEAN_ASSIGN_OR_RETURN(
      t->loop_, TrainLoop::Create(t.get(), t->spec_, options, GradientNorm::kAlways, targets,
                                  std::move(state)));
  return t;
}

std::vector<AdaptationShape> AutoregressiveTrainer::adaptation_shapes() const {
  return AutoregressiveAdaptationShapes(kind_, spec_, sequences_);
}

void AutoregressiveTrainer::AddShard(ShardRange range, const std::vector<MatR<double>>& targets) {
  Shard shard;
  shard.first = range.first;
  SetTrainingInputs(kind_, spec_, options_.closed_loop_ratio, targets, range.first, range.rows,
                    &shard.inputs);
  for (const AdaptationShape& a : adaptation_shapes())
    shard.a_grad.emplace_back(a.cols, range.rows);
  shard.kernel = std::make_unique<AutoregressiveKernel<float>>(kind_, spec_, layout_, range.rows);
  shards_.push_back(std::move(shard));
}

void AutoregressiveTrainer::BeginPass(const TrainingState& state) {
  fused_.Compute(kind_, spec_, layout_, state.weights.data());
}

void AutoregressiveTrainer::RunShard(int s, const TrainingState& state, bool train,
                                     const std::atomic<bool>* stop, float* weight_grad) {
  const bool si = kind_ == ModelKind::kSi;
  Shard& shard = shards_[s];
  AutoregressiveInputs<float>& in = shard.inputs;
  if (si) {
    for (int l = 0; l < spec_.num_layers(); ++l)
      in.a[l] = state.a[l].middleRows(shard.first, in.rows).transpose();
  }
  SetEpochDraws(kind_, spec_, options_, shard.first, sequences_, static_cast<uint64_t>(state.epoch),
                train, &in);
  in.stop = stop;
  shard.kernel->Forward(state.weights.data(), fused_, in);
  if (!train) return;
  shard.kernel->Backward(state.weights.data(), fused_, in, weight_grad,
                         si ? &shard.a_grad : nullptr);
}

void AutoregressiveTrainer::AdaptationGradients(std::vector<GradientGroup>* groups) {
  for (size_t l = 0; l < a_grad_.size(); ++l) {
    for (const Shard& shard : shards_)
      a_grad_[l].middleRows(shard.first, shard.inputs.rows) = shard.a_grad[l].transpose();
    groups->emplace_back(a_grad_[l].data(), a_grad_[l].size());
  }
}

void AutoregressiveTrainer::StepAdaptation(ThreadPool* pool, TrainingState* state) {
  if (a_grad_.empty()) return;  // FM has no A
  const float a_step = state->a_adam.BeginStep();
  int offset = 0;
  for (size_t l = 0; l < a_grad_.size(); ++l) {
    const int n = static_cast<int>(state->a[l].size());
    state->a_adam.Update(state->a[l].data(), a_grad_[l].data(), offset, n, a_step);
    offset += n;
  }
}

}  // namespace glean::models
