#include "models/pvrnn_planner.h"

#include <algorithm>
#include <memory>
#include <vector>

#include "models/adam.h"
#include "models/noise.h"
#include "models/pvrnn_kernel.h"

namespace glean::models {
namespace {

// The frozen network and the request every shard plans from. Constant during the loop.
class PvrnnFamily final : public PlanFamily {
 public:
  PvrnnFamily(const Model& model, const PlanFrames& frames, const PlanOptions& options)
      : PlanFamily(model.spec.timesteps),
        model_(model),
        frames_(frames),
        options_(options),
        layout_(model.spec) {
    fused_.Compute(model.spec, layout_, model.weights.data());
    adam_.learning_rate = options.rate;
    adam_.epsilon = options.rate / 10;
    for (int k = 0; k < model.spec.timesteps; ++k) every_step_.push_back(k);
  }

  std::unique_ptr<PlanShard> MakeShard(ShardRange range, int candidates) const override;

  int trained_sequences() const override { return model_.a.empty() ? 0 : model_.sequences; }

  std::vector<double> Complexity(const MatR<double>& kld) const override {
    const NetworkSpec& spec = model_.spec;
    std::vector<double> out;
    for (int l = 0; l < spec.num_layers(); ++l) {
      const double per_unit = 2.0 / spec.layers[l].z_units;
      double c = spec.w_init * per_unit * kld(0, l);
      for (int k = 1; k < spec.timesteps; ++k) c += spec.layers[l].w * per_unit * kld(k, l);
      out.push_back(c);
    }
    return out;
  }

 private:
  friend class PvrnnShard;
  const Model& model_;
  const PlanFrames& frames_;
  const PlanOptions& options_;
  const ParamLayout layout_;
  FusedWeights<float> fused_;
  AdamOptions adam_;
  std::vector<int> every_step_;
};

// One shard's candidates: their A per layer [2Z, T*B], its gradient and Adam over it.
class PvrnnShard final : public PlanShard {
 public:
  PvrnnShard(const PvrnnFamily& family, ShardRange range, int candidates)
      : f_(family), first_(range.first), candidates_(candidates) {
    const NetworkSpec& spec = f_.model_.spec;
    const int T = spec.timesteps, B = range.rows;
    inputs_.rows = B;
    for (const LayerSpec& l : spec.layers) {
      inputs_.a.push_back(MatR<float>::Zero(2 * l.z_units, T * B));
      inputs_.eps.emplace_back(l.z_units, T * B);
      a_grad_.emplace_back(2 * l.z_units, T * B);
      adam_.emplace_back(2 * l.z_units * T * B, f_.adam_);
    }
    Retarget();
    kernel_ = std::make_unique<PvrnnKernel<float>>(spec, f_.layout_, B);
  }

  void Step(uint64_t iteration) override {
    const float* weights = f_.model_.weights.data();
    DrawNoise(iteration);
    kernel_->Forward(weights, f_.fused_, inputs_);
    kernel_->Backward(weights, f_.fused_, inputs_, nullptr, &a_grad_);
    for (size_t l = 0; l < adam_.size(); ++l) adam_[l].Step(inputs_.a[l].data(), a_grad_[l].data());
    if (frozen_steps_ > 0) {
      const int cols = frozen_steps_ * inputs_.rows;
      for (size_t l = 0; l < adam_.size(); ++l) inputs_.a[l].leftCols(cols) = frozen_[l];
    }
  }

  void Forward(uint64_t iteration, bool every_frame) override {
    DrawNoise(iteration);
    // The output layer runs only at the steps the loss scores; decoding needs all of them.
    const std::vector<int> scored = inputs_.scored_steps;
    if (every_frame) inputs_.scored_steps = f_.every_step_;
    kernel_->Forward(f_.model_.weights.data(), f_.fused_, inputs_);
    if (every_frame) inputs_.scored_steps = scored;
  }

  void ForwardAtMean() override {
    for (MatR<float>& eps : inputs_.eps) eps.setZero();
    const std::vector<int> scored = inputs_.scored_steps;
    inputs_.scored_steps = f_.every_step_;
    kernel_->Forward(f_.model_.weights.data(), f_.fused_, inputs_);
    inputs_.scored_steps = scored;
  }

  void Retarget() override {
    SetPvrnnPlanTargets(f_.frames_, f_.model_.spec.timesteps, &inputs_);
    // A of the steps before the window keeps what was inferred while they were in it.
    const int frozen = f_.frames_.window_first;
    if (frozen > frozen_steps_) {
      frozen_.clear();
      for (const MatR<float>& a : inputs_.a) frozen_.push_back(a.leftCols(frozen * inputs_.rows));
      frozen_steps_ = frozen;
    }
  }

  void CopyRow(const PlanShard& from_shard, int from_row, int to_row) override {
    const auto& from = static_cast<const PvrnnShard&>(from_shard);
    const int T = f_.model_.spec.timesteps, B = inputs_.rows, Bf = from.inputs_.rows;
    for (size_t l = 0; l < inputs_.a.size(); ++l) {
      MatR<float>& a = inputs_.a[l];
      const MatR<float>& fa = from.inputs_.a[l];
      VecX<float> m = adam_[l].m(), v = adam_[l].v();
      const int cols = T * B, from_cols = T * Bf;
      for (int r = 0; r < a.rows(); ++r) {
        for (int k = 0; k < T; ++k) {
          a(r, k * B + to_row) = fa(r, k * Bf + from_row);
          m[r * cols + k * B + to_row] = from.adam_[l].m()[r * from_cols + k * Bf + from_row];
          v[r * cols + k * B + to_row] = from.adam_[l].v()[r * from_cols + k * Bf + from_row];
        }
        for (int k = 0; k < frozen_steps_; ++k) {
          frozen_[l](r, k * B + to_row) = from.frozen_[l](r, k * Bf + from_row);
        }
      }
      adam_[l].Restore(from.adam_[l].step(), m, v);
    }
  }

  // The model's A is [T * N, 2Z] with row k * N + n; a shard's [2Z, T * B] with column k * B + i.
  void LoadTrained(int row, int sequence) override {
    const Model& m = f_.model_;
    const int T = m.spec.timesteps, B = inputs_.rows, N = m.sequences;
    for (size_t l = 0; l < inputs_.a.size(); ++l) {
      for (int k = 0; k < T; ++k)
        inputs_.a[l].col(k * B + row) = m.a[l].row(k * N + sequence).transpose();
    }
  }

  const VecX<float>& row_loss() const override { return kernel_->loss().row_loss; }

  Trajectory Decode(int row, int first_frame) const override {
    const int T = f_.model_.spec.timesteps, C = f_.model_.spec.codec.channels(), B = inputs_.rows;
    MatR<double> enc(T - first_frame, C);
    for (int k = first_frame; k < T; ++k) {
      for (int c = 0; c < C; ++c) enc(k - first_frame, c) = kernel_->output()(k * B + row, c);
    }
    return f_.model_.spec.codec.DecodeExpectation(enc);
  }

  MatR<double> Kld(int row) const override {
    const int T = f_.model_.spec.timesteps, L = f_.model_.spec.num_layers(), B = inputs_.rows;
    MatR<double> kl(T, L);
    for (int k = 0; k < T; ++k) {
      for (int l = 0; l < L; ++l) kl(k, l) = kernel_->kl()(k * B + row, l);
    }
    return kl;
  }

 private:
  void DrawNoise(uint64_t iteration) {
    const CounterRng noise = NoiseStream(f_.options_.seed, NoisePurpose::kPosterior, iteration);
    const int T = f_.model_.spec.timesteps;
    for (size_t l = 0; l < inputs_.eps.size(); ++l) {
      FillNormals(noise, static_cast<int>(l), first_, candidates_, T, &inputs_.eps[l]);
    }
  }

  const PvrnnFamily& f_;
  const int first_, candidates_;
  ShardInputs<float> inputs_;
  std::unique_ptr<PvrnnKernel<float>> kernel_;
  std::vector<MatR<float>> a_grad_;
  std::vector<Adam<float>> adam_;  // per layer, over that layer's A
  // Online planning: A of steps 0..frozen_steps_-1 as it was when they left the window.
  int frozen_steps_ = 0;
  std::vector<MatR<float>> frozen_;
};

std::unique_ptr<PlanShard> PvrnnFamily::MakeShard(ShardRange range, int candidates) const {
  return std::make_unique<PvrnnShard>(*this, range, candidates);
}

}  // namespace

template <typename S>
void SetPvrnnPlanTargets(const PlanFrames& fr, int timesteps, ShardInputs<S>* in) {
  const int T = timesteps, B = in->rows, C = static_cast<int>(fr.initial_enc.cols());
  const int t = fr.last_observed();
  in->weighted_target.setZero(C, T * B);
  in->log_target.setZero(C, T * B);
  in->frame_weight.setZero(T * B);
  in->scored_steps.clear();
  auto score = [&](int k, double weight, const auto& target_of_channel) {
    in->scored_steps.push_back(k);
    in->frame_weight.segment(k * B, B).setConstant(static_cast<S>(weight));
    for (int i = 0; i < B; ++i) {
      for (int c = 0; c < C; ++c) SetTarget(in, c, k * B + i, target_of_channel(c));
    }
  };
  // The observed frames in the window (frame 0, the initial frame, at least), ascending.
  for (int k = fr.window_first; k <= t; ++k) {
    score(k, fr.ObservedFrameWeight(),
          [&](int c) { return static_cast<S>(fr.ObservedEncoded(k)(0, c)); });
  }
  // Held frames not yet observed: the initial frame's values on the held channels.
  for (int k = std::max(t + 1, 1); k <= fr.hold_frames; ++k) {
    score(k, fr.frame_weight,
          [&](int c) { return static_cast<S>(fr.initial_enc(0, c)) * fr.hold_mask[c]; });
  }
  if (t < T - 1) {
    score(T - 1, fr.GoalFrameWeight(),
          [&](int c) { return static_cast<S>(fr.goal_enc(0, c)) * fr.goal_mask[c]; });
  }
}

template void SetPvrnnPlanTargets(const PlanFrames&, int, ShardInputs<float>*);
template void SetPvrnnPlanTargets(const PlanFrames&, int, ShardInputs<double>*);

std::unique_ptr<PlanFamily> MakePvrnnFamily(const Model& model, const PlanFrames& frames,
                                            const PlanOptions& options) {
  return std::make_unique<PvrnnFamily>(model, frames, options);
}

}  // namespace glean::models
