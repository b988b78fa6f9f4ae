#include "models/pvrnn_planner.h"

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
    // Frame 0, the held frames 1..H, and the goal frame, ascending.
    scored_steps_ = {0};
    for (int k = 1; k <= frames.hold_frames; ++k) scored_steps_.push_back(k);
    scored_steps_.push_back(model.spec.timesteps - 1);
    for (int k = 0; k < model.spec.timesteps; ++k) every_step_.push_back(k);
  }

  std::unique_ptr<PlanShard> MakeShard(ShardRange range, int candidates) const override;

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
  std::vector<int> scored_steps_, every_step_;
};

// One shard's candidates: their A per layer [2Z, T*B], its gradient and Adam over it.
class PvrnnShard final : public PlanShard {
 public:
  PvrnnShard(const PvrnnFamily& family, ShardRange range, int candidates)
      : f_(family), first_(range.first), candidates_(candidates) {
    const NetworkSpec& spec = f_.model_.spec;
    const PlanFrames& fr = f_.frames_;
    const int T = spec.timesteps, C = spec.codec.channels(), B = range.rows, H = fr.hold_frames;
    ShardInputs<float>& in = inputs_;
    in.rows = B;
    in.weighted_target.setZero(C, T * B);
    in.log_target.setZero(C, T * B);
    for (int i = 0; i < B; ++i) {
      for (int c = 0; c < C; ++c) {
        const float initial_c = static_cast<float>(fr.initial_enc(0, c));
        SetTarget(&in, c, i, initial_c);
        for (int k = 1; k <= H; ++k) SetTarget(&in, c, k * B + i, initial_c * fr.hold_mask[c]);
        SetTarget(&in, c, (T - 1) * B + i, static_cast<float>(fr.goal_enc(0, c)) * fr.goal_mask[c]);
      }
    }
    in.frame_weight.setZero(T * B);
    in.frame_weight.head((H + 1) * B).setConstant(static_cast<float>(fr.frame_weight));
    in.frame_weight.tail(B).setConstant(static_cast<float>(fr.frame_weight));
    in.scored_steps = f_.scored_steps_;
    for (const LayerSpec& l : spec.layers) {
      in.a.push_back(MatR<float>::Zero(2 * l.z_units, T * B));
      in.eps.emplace_back(l.z_units, T * B);
      a_grad_.emplace_back(2 * l.z_units, T * B);
      adam_.emplace_back(2 * l.z_units * T * B, f_.adam_);
    }
    kernel_ = std::make_unique<PvrnnKernel<float>>(spec, f_.layout_, B);
  }

  void Step(uint64_t iteration) override {
    const float* weights = f_.model_.weights.data();
    DrawNoise(iteration);
    kernel_->Forward(weights, f_.fused_, inputs_);
    kernel_->Backward(weights, f_.fused_, inputs_, nullptr, &a_grad_);
    for (size_t l = 0; l < adam_.size(); ++l) adam_[l].Step(inputs_.a[l].data(), a_grad_[l].data());
  }

  void Forward(uint64_t iteration, bool every_frame) override {
    DrawNoise(iteration);
    // The output layer runs only at the steps the loss scores; decoding needs all of them.
    if (every_frame) inputs_.scored_steps = f_.every_step_;
    kernel_->Forward(f_.model_.weights.data(), f_.fused_, inputs_);
    if (every_frame) inputs_.scored_steps = f_.scored_steps_;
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
};

std::unique_ptr<PlanShard> PvrnnFamily::MakeShard(ShardRange range, int candidates) const {
  return std::make_unique<PvrnnShard>(*this, range, candidates);
}

}  // namespace

std::unique_ptr<PlanFamily> MakePvrnnFamily(const Model& model, const PlanFrames& frames,
                                            const PlanOptions& options) {
  return std::make_unique<PvrnnFamily>(model, frames, options);
}

}  // namespace glean::models
