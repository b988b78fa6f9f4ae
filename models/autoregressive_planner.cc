#include "models/autoregressive_planner.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "models/adam.h"
#include "models/autoregressive_kernel.h"
#include "models/motor_inputs.h"
#include "models/noise.h"

namespace glean::models {
namespace {

// FM's initial motor variables: u of the initial motor value, its fraction of the codec range
// kept this far from 0 and 1, plus this much standard-normal noise.
constexpr double kMotorFractionMargin = 1e-3;
constexpr double kMotorInitNoise = 0.3;

// The frozen FM or SI network and the request every shard plans from. Constant during the loop.
class AutoregressiveFamily final : public PlanFamily {
 public:
  AutoregressiveFamily(const Model& model, std::vector<int> motor_dims, const PlanFrames& frames,
                       const PlanOptions& options)
      : PlanFamily(model.spec.timesteps),
        model_(model),
        si_(model.kind == ModelKind::kSi),
        steps_(AutoregressiveSteps(model.kind, model.spec)),
        layout_(model.kind, model.spec),
        motor_dims_(std::move(motor_dims)),
        frames_(frames),
        options_(options) {
    fused_.Compute(model.kind, model.spec, layout_, model.weights.data());
    adam_.learning_rate = options.rate;
    adam_.epsilon = options.rate / 10;
  }

  std::unique_ptr<PlanShard> MakeShard(ShardRange range, int candidates) const override;

  // SI: its trained initial latents; FM plans motor commands and holds none.
  int trained_sequences() const override { return si_ && !model_.a.empty() ? model_.sequences : 0; }

  // SI: w_I (2 / Z_l) KL of the initial latent; FM has no latent.
  std::vector<double> Complexity(const MatR<double>& kld) const override {
    const NetworkSpec& spec = model_.spec;
    std::vector<double> out(spec.num_layers(), 0.0);
    if (!si_) return out;
    for (size_t l = 0; l < out.size(); ++l)
      out[l] = spec.w_init * 2.0 / spec.layers[l].z_units * kld(0, l);
    return out;
  }

 private:
  friend class AutoregressiveShard;
  const Model& model_;
  const bool si_;
  const int steps_;  // S
  const AutoregressiveLayout layout_;
  const std::vector<int> motor_dims_;  // FM: the dims a goal does not give
  const PlanFrames& frames_;
  const PlanOptions& options_;
  AutoregressiveFused<float> fused_;
  AdamOptions adam_;
};

// One shard's candidates: SI's A per layer [2Z, B] or FM's u [motor dims, S*B], and Adam.
class AutoregressiveShard final : public PlanShard {
 public:
  AutoregressiveShard(const AutoregressiveFamily& family, ShardRange range, int candidates)
      : f_(family), first_(range.first), candidates_(candidates) {
    const NetworkSpec& spec = f_.model_.spec;
    const int C = spec.codec.channels(), B = range.rows, SB = f_.steps_ * B;
    inputs_.rows = B;
    inputs_.given.setZero(C, SB);
    inputs_.feedback.setOnes(C);
    if (f_.si_) {
      InitLatent();
    } else {
      InitMotor();
    }
    Retarget();
    kernel_ = std::make_unique<AutoregressiveKernel<float>>(f_.model_.kind, spec, f_.layout_, B);
  }

  void Step(uint64_t iteration) override {
    const float* weights = f_.model_.weights.data();
    Forward(iteration, false);
    kernel_->Backward(weights, f_.fused_, inputs_, nullptr, f_.si_ ? &a_grad_ : nullptr);
    if (f_.si_) {
      for (size_t l = 0; l < adam_.size(); ++l)
        adam_[l].Step(inputs_.a[l].data(), a_grad_[l].data());
    } else {
      MotorGradient(f_.model_.spec.codec, f_.motor_dims_, motor_, inputs_.given,
                    kernel_->input_grad(), inputs_.rows, &motor_grad_);
      adam_[0].Step(motor_.data(), motor_grad_.data());
      // The observed steps' commands are what was executed.
      if (frozen_motor_.cols() > 0) motor_.leftCols(frozen_motor_.cols()) = frozen_motor_;
    }
  }

  // Every step's output is computed on every pass.
  void Forward(uint64_t iteration, bool /*every_frame*/) override {
    if (f_.si_) {
      const CounterRng noise = NoiseStream(f_.options_.seed, NoisePurpose::kPosterior, iteration);
      for (size_t l = 0; l < inputs_.eps.size(); ++l) {
        FillNormals(noise, static_cast<int>(l), first_, candidates_, 1, &inputs_.eps[l]);
      }
    } else {
      SetMotorInputs(f_.model_.spec.codec, f_.motor_dims_, motor_, inputs_.rows, &inputs_.given);
    }
    kernel_->Forward(f_.model_.weights.data(), f_.fused_, inputs_);
  }

  void ForwardAtMean() override {
    if (f_.si_) {
      for (MatR<float>& eps : inputs_.eps) eps.setZero();
    } else {
      SetMotorInputs(f_.model_.spec.codec, f_.motor_dims_, motor_, inputs_.rows, &inputs_.given);
    }
    kernel_->Forward(f_.model_.weights.data(), f_.fused_, inputs_);
  }

  // SI: the model's A is [N, 2Z] per layer; a shard's [2Z, B].
  void LoadTrained(int row, int sequence) override {
    for (size_t l = 0; l < inputs_.a.size(); ++l) {
      inputs_.a[l].col(row) = f_.model_.a[l].row(sequence).transpose();
    }
  }

  const VecX<float>& row_loss() const override { return kernel_->loss().row_loss; }

  Trajectory Decode(int row, int first_frame) const override {
    const Trajectory plan = WholePlan(row);
    return plan.bottomRows(plan.rows() - first_frame);
  }

  MatR<double> Kld(int row) const override {
    const NetworkSpec& spec = f_.model_.spec;
    MatR<double> kl = MatR<double>::Zero(spec.timesteps, spec.num_layers());
    if (f_.si_) {
      for (int l = 0; l < spec.num_layers(); ++l) kl(0, l) = kernel_->kl()(l, row);
    }
    return kl;
  }

  // SI's step k outputs frame k; FM's step k outputs frame k + 1 and reads the observed frames
  // 1..t as its inputs.
  void Retarget() override {
    const PlanFrames& fr = f_.frames_;
    const NetworkSpec& spec = f_.model_.spec;
    const int S = f_.steps_, C = spec.codec.channels(), B = inputs_.rows, SB = S * B;
    const int T = spec.timesteps, t = fr.last_observed();
    AutoregressiveInputs<float>& in = inputs_;
    in.weighted_target.setZero(C, SB);
    in.log_target.setZero(C, SB);
    in.frame_weight.setZero(SB);
    in.scored.assign(S, false);
    auto score = [&](int step, double weight, const auto& target_of_channel) {
      in.scored[step] = true;
      in.frame_weight.segment(step * B, B).setConstant(static_cast<float>(weight));
      for (int i = 0; i < B; ++i) {
        for (int c = 0; c < C; ++c)
          SetAutoregressiveTarget(&in, c, step * B + i, target_of_channel(c));
      }
    };
    auto observed = [&](int k) {
      return [&fr, k](int c) { return static_cast<float>(fr.ObservedEncoded(k)(0, c)); };
    };
    auto held = [&](int c) { return static_cast<float>(fr.initial_enc(0, c)) * fr.hold_mask[c]; };
    auto goal = [&](int c) { return static_cast<float>(fr.goal_enc(0, c)) * fr.goal_mask[c]; };
    if (f_.si_) {
      for (int k = fr.window_first; k <= t; ++k) score(k, fr.ObservedFrameWeight(), observed(k));
      for (int k = std::max(t + 1, 1); k <= fr.hold_frames; ++k) score(k, fr.frame_weight, held);
      if (t < T - 1) score(S - 1, fr.GoalFrameWeight(), goal);
      return;
    }
    for (int k = std::max(t + 1, 1); k <= fr.hold_frames; ++k) score(k - 1, fr.frame_weight, held);
    if (t < T - 1) {
      score(S - 1, fr.GoalFrameWeight(), goal);
    } else {
      score(S - 1, fr.ObservedFrameWeight(), observed(T - 1));
    }
    ForceObservedSteps(std::min(t, S - 1));
  }

  void CopyRow(const PlanShard& from_shard, int from_row, int to_row) override {
    const auto& from = static_cast<const AutoregressiveShard&>(from_shard);
    const int B = inputs_.rows, Bf = from.inputs_.rows, S = f_.steps_;
    if (f_.si_) {
      for (size_t l = 0; l < inputs_.a.size(); ++l) {
        VecX<float> m = adam_[l].m(), v = adam_[l].v();
        for (int r = 0; r < inputs_.a[l].rows(); ++r) {
          inputs_.a[l](r, to_row) = from.inputs_.a[l](r, from_row);
          m[r * B + to_row] = from.adam_[l].m()[r * Bf + from_row];
          v[r * B + to_row] = from.adam_[l].v()[r * Bf + from_row];
        }
        adam_[l].Restore(from.adam_[l].step(), m, v);
      }
      return;
    }
    VecX<float> m = adam_[0].m(), v = adam_[0].v();
    for (int r = 0; r < motor_.rows(); ++r) {
      for (int s = 0; s < S; ++s) {
        motor_(r, s * B + to_row) = from.motor_(r, s * Bf + from_row);
        m[r * S * B + s * B + to_row] = from.adam_[0].m()[r * S * Bf + s * Bf + from_row];
        v[r * S * B + s * B + to_row] = from.adam_[0].v()[r * S * Bf + s * Bf + from_row];
      }
    }
    adam_[0].Restore(from.adam_[0].step(), m, v);
  }

 private:
  // FM: steps 1..forced read the observed frames (senses and commands) with no feedback; their
  // motor variables hold the observed commands and stay there.
  void ForceObservedSteps(int forced) {
    const NetworkSpec& spec = f_.model_.spec;
    const PlanFrames& fr = f_.frames_;
    const int C = spec.codec.channels(), B = inputs_.rows;
    for (int s = inputs_.forced_steps + 1; s <= forced; ++s) {
      for (int i = 0; i < B; ++i) {
        for (int c = 0; c < C; ++c) {
          inputs_.given(c, s * B + i) = static_cast<float>(fr.ObservedEncoded(s)(0, c));
        }
        for (size_t m = 0; m < f_.motor_dims_.size(); ++m) {
          motor_(m, s * B + i) =
              MotorLogit(spec.codec.dim(f_.motor_dims_[m]), fr.observed(s - 1, f_.motor_dims_[m]));
        }
      }
    }
    inputs_.forced_steps = forced;
    if (forced > 0) frozen_motor_ = motor_.leftCols((forced + 1) * B);
  }

  // FM's u for a raw motor value, its fraction of the codec range kept off 0 and 1.
  static float MotorLogit(const DimCodec& d, double value) {
    const double f = std::clamp((value - d.min) / (d.max - d.min), kMotorFractionMargin,
                                1 - kMotorFractionMargin);
    return static_cast<float>(std::log(f / (1 - f)));
  }

  // SI: A starts at 0.
  void InitLatent() {
    const NetworkSpec& spec = f_.model_.spec;
    AutoregressiveInputs<float>& in = inputs_;
    const int B = in.rows;
    for (const LayerSpec& l : spec.layers) {
      in.a.push_back(MatR<float>::Zero(2 * l.z_units, B));
      in.eps.emplace_back(l.z_units, B);
      a_grad_.emplace_back(2 * l.z_units, B);
      adam_.emplace_back(2 * l.z_units * B, f_.adam_);
    }
  }

  // FM: step 0 reads the initial frame; the motor channels take no feedback; u starts at the
  // initial pose plus noise.
  void InitMotor() {
    const NetworkSpec& spec = f_.model_.spec;
    const PlanFrames& fr = f_.frames_;
    const int C = spec.codec.channels(), B = inputs_.rows, S = f_.steps_;
    for (int i = 0; i < B; ++i) {
      for (int c = 0; c < C; ++c) inputs_.given(c, i) = static_cast<float>(fr.initial_enc(0, c));
    }
    for (int j : f_.motor_dims_) {
      inputs_.feedback.segment(spec.codec.offset(j), spec.codec.dim(j).bins).setZero();
    }
    const CounterRng init_rng = NoiseStream(f_.options_.seed, NoisePurpose::kPlanInit, 0);
    const int M = static_cast<int>(f_.motor_dims_.size());
    motor_.setZero(M, S * B);
    for (int s = 1; s < S; ++s) {
      for (int i = 0; i < B; ++i) {
        const uint64_t row = static_cast<uint64_t>(first_ + i) * S + s;
        for (int m = 0; m < M; ++m) {
          const DimCodec& d = spec.codec.dim(f_.motor_dims_[m]);
          const double f = std::clamp((fr.initial[f_.motor_dims_[m]] - d.min) / (d.max - d.min),
                                      kMotorFractionMargin, 1 - kMotorFractionMargin);
          motor_(m, s * B + i) = static_cast<float>(
              std::log(f / (1 - f)) + kMotorInitNoise * NormalAt(init_rng, row * M + m));
        }
      }
    }
    adam_.emplace_back(M * S * B, f_.adam_);
  }

  // The whole plan of row `row` from the last forward pass, raw.
  Trajectory WholePlan(int row) const {
    const NetworkSpec& spec = f_.model_.spec;
    const int T = spec.timesteps, C = spec.codec.channels(), B = inputs_.rows;
    const MatR<float>& y = kernel_->output();
    MatR<double> enc(T, C);
    if (f_.si_) {
      for (int k = 0; k < T; ++k) enc.row(k) = y.col(k * B + row).transpose().cast<double>();
      return spec.codec.DecodeExpectation(enc);
    }
    enc.row(0) = f_.frames_.initial_enc.row(0);
    for (int k = 1; k < T; ++k) enc.row(k) = y.col((k - 1) * B + row).transpose().cast<double>();
    Trajectory plan = spec.codec.DecodeExpectation(enc);
    plan.row(0) = f_.frames_.initial.transpose();
    // The motor dims of frames 1..T-2: the optimised inputs, exactly; the last frame's: the
    // prediction, which no input reads.
    for (int k = 1; k < f_.steps_; ++k) {
      for (size_t m = 0; m < f_.motor_dims_.size(); ++m) {
        plan(k, f_.motor_dims_[m]) = MotorValue(spec.codec.dim(f_.motor_dims_[m]),
                                                static_cast<double>(motor_(m, k * B + row)));
      }
    }
    return plan;
  }

  const AutoregressiveFamily& f_;
  const int first_, candidates_;
  AutoregressiveInputs<float> inputs_;
  std::unique_ptr<AutoregressiveKernel<float>> kernel_;
  std::vector<MatR<float>> a_grad_;  // SI, per layer [2Z, B]
  std::vector<Adam<float>> adam_;    // SI: per layer over A; FM: one over the motor variables
  MatR<float> motor_;                // FM: u, [motor dims, S*B]
  MatR<float> motor_grad_;
  MatR<float> frozen_motor_;  // FM online: u of steps 0..forced_steps, the observed commands
};

std::unique_ptr<PlanShard> AutoregressiveFamily::MakeShard(ShardRange range, int candidates) const {
  return std::make_unique<AutoregressiveShard>(*this, range, candidates);
}

}  // namespace

absl::StatusOr<std::unique_ptr<PlanFamily>> MakeAutoregressiveFamily(const Model& model,
                                                                     const PlanFrames& frames,
                                                                     const PlanOptions& options) {
  const NetworkSpec& spec = model.spec;
  const int weights = AutoregressiveLayout(model.kind, spec).total();
  if (static_cast<int>(model.weights.size()) != weights) {
    return absl::InvalidArgumentError(absl::StrCat("model: ", model.weights.size(), " weights; an ",
                                                   ModelKindName(model.kind),
                                                   " model of this architecture has ", weights));
  }
  const int D = spec.codec.raw_dims();
  std::vector<bool> in_goal(D, false);
  for (int g : frames.goal_dims) in_goal[g] = true;
  std::vector<int> motor_dims;
  for (int j = 0; j < D; ++j) {
    if (!in_goal[j]) motor_dims.push_back(j);
  }
  if (model.kind == ModelKind::kFm && motor_dims.empty()) {
    return absl::InvalidArgumentError(
        "model: the goal gives every dim, so an fm model has no motor inputs to plan");
  }
  return std::make_unique<AutoregressiveFamily>(model, std::move(motor_dims), frames, options);
}

}  // namespace glean::models
