#include "models/look_ahead.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "models/adam.h"
#include "models/autoregressive_kernel.h"
#include "models/autoregressive_trainer.h"
#include "models/generator.h"
#include "models/noise.h"
#include "models/pvrnn_kernel.h"

namespace glean::models {
namespace {

absl::Status CheckOptions(const LookAheadOptions& o) {
  if (o.iterations < 1 || o.iterations > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("iterations = ", o.iterations, "; need 1..100000"));
  }
  if (!(o.rate > 0 && o.rate <= 10)) {
    return absl::InvalidArgumentError(absl::StrCat("rate = ", o.rate, "; need (0, 10]"));
  }
  if (!(o.closed_loop_ratio >= 0 && o.closed_loop_ratio <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("closed_loop_ratio = ", o.closed_loop_ratio, "; need [0, 1]"));
  }
  return absl::OkStatus();
}

AdamOptions AdamAt(const LookAheadOptions& o) {
  AdamOptions adam;
  adam.learning_rate = o.rate;
  adam.epsilon = o.rate / 10;
  return adam;
}

// GLean: for each window 0..t, A by error regression on frames 0..t, then frame t+1 from the
// posterior means up to t and the prior mean at t+1.
Trajectory GleanLookAhead(const Model& model, const MatR<double>& enc,
                          const LookAheadOptions& options) {
  const NetworkSpec& spec = model.spec;
  const int T = spec.timesteps, C = spec.codec.channels(), L = spec.num_layers();
  const float inv_channels = 1.0f / static_cast<float>(C);
  Trajectory predicted(T, spec.codec.raw_dims());
  std::vector<MatR<float>> a(L);  // per layer [2Z, steps so far], carried between windows
  for (int l = 0; l < L; ++l) a[l].setZero(2 * spec.layers[l].z_units, 0);
  for (int t = 0; t + 1 < T; ++t) {
    NetworkSpec window = spec;
    window.timesteps = t + 1;
    const ParamLayout layout(window);
    FusedWeights<float> fused;
    fused.Compute(window, layout, model.weights.data());
    ShardInputs<float> in;
    in.rows = 1;
    in.weighted_target.setZero(C, t + 1);
    in.log_target.setZero(C, t + 1);
    for (int k = 0; k <= t; ++k) {
      for (int c = 0; c < C; ++c) SetTarget(&in, c, k, static_cast<float>(enc(k, c)));
      in.scored_steps.push_back(k);
    }
    in.frame_weight.setConstant(t + 1, inv_channels);
    std::vector<MatR<float>> grad;
    std::vector<Adam<float>> adam;
    for (int l = 0; l < L; ++l) {
      const int z = spec.layers[l].z_units;
      MatR<float> grown = MatR<float>::Zero(2 * z, t + 1);
      grown.leftCols(t) = a[l];
      in.a.push_back(std::move(grown));
      in.eps.emplace_back(z, t + 1);
      grad.emplace_back(2 * z, t + 1);
      adam.emplace_back(2 * z * (t + 1), AdamAt(options));
    }
    PvrnnKernel<float> kernel(window, layout, 1);
    for (int it = 0; it < options.iterations; ++it) {
      const CounterRng noise = NoiseStream(options.seed, NoisePurpose::kPosterior,
                                           static_cast<uint64_t>(t) * options.iterations + it);
      for (int l = 0; l < L; ++l) FillNormals(noise, l, 0, 1, t + 1, &in.eps[l]);
      kernel.Forward(model.weights.data(), fused, in);
      kernel.Backward(model.weights.data(), fused, in, nullptr, &grad);
      for (int l = 0; l < L; ++l) adam[l].Step(in.a[l].data(), grad[l].data());
    }
    for (int l = 0; l < L; ++l) a[l] = in.a[l];

    // Frame t+1: the means of the posterior up to t, the prior's mean at t+1 (noise 0).
    NetworkSpec next = spec;
    next.timesteps = t + 2;
    std::vector<MatR<double>> a_rows, eps;
    for (int l = 0; l < L; ++l) {
      const int z = spec.layers[l].z_units;
      MatR<double> rows = MatR<double>::Zero(t + 2, 2 * z);
      rows.topRows(t + 1) = a[l].transpose().cast<double>();
      a_rows.push_back(std::move(rows));
      eps.push_back(MatR<double>::Zero(t + 2, z));
    }
    const Generation g = GenerateWithNoise(next, model.weights, a_rows, eps, eps, t + 1);
    predicted.row(t + 1) = g.trajectories[0].row(t + 1);
  }
  return predicted;
}

// FM and SI read the true frames as they did in training (autoregressive_trainer.h): on the
// sensory channels blended with their own previous output by the closed-loop ratio, FM's motor
// channels as they are. FM: one pass; output s predicts frame s+1 from frames 0..s. SI: per window,
// the initial latent by error regression on frames 0..t; output t+1 is the prediction.
Trajectory AutoregressiveLookAhead(const Model& model, ModelKind kind, const MatR<double>& enc,
                                   const LookAheadOptions& options) {
  const NetworkSpec& spec = model.spec;
  const bool si = kind == ModelKind::kSi;
  const int T = spec.timesteps, C = spec.codec.channels(), L = spec.num_layers(),
            S = AutoregressiveSteps(kind, spec);
  const AutoregressiveLayout layout(kind, spec);
  AutoregressiveFused<float> fused;
  fused.Compute(kind, spec, layout, model.weights.data());
  AutoregressiveInputs<float> in;
  SetTrainingInputs(kind, spec, options.closed_loop_ratio, {enc}, 0, 1, &in);
  in.frame_weight.setZero(S);
  in.scored.assign(S, false);
  AutoregressiveKernel<float> kernel(kind, spec, layout, 1);
  MatR<double> out(T, C);
  out.row(0) = enc.row(0);
  if (!si) {
    kernel.Forward(model.weights.data(), fused, in);
    for (int s = 0; s < S; ++s) out.row(s + 1) = kernel.output().col(s).transpose().cast<double>();
  } else {
    std::vector<MatR<float>> grad;
    for (const LayerSpec& l : spec.layers) grad.emplace_back(2 * l.z_units, 1);
    const float inv_channels = 1.0f / static_cast<float>(C);
    for (int t = 0; t + 1 < T; ++t) {
      in.scored[t] = true;
      in.frame_weight[t] = inv_channels;
      std::vector<Adam<float>> adam;
      for (const LayerSpec& l : spec.layers) adam.emplace_back(2 * l.z_units, AdamAt(options));
      for (int it = 0; it < options.iterations; ++it) {
        const CounterRng noise = NoiseStream(options.seed, NoisePurpose::kPosterior,
                                             static_cast<uint64_t>(t) * options.iterations + it);
        for (int l = 0; l < L; ++l) FillNormals(noise, l, 0, 1, 1, &in.eps[l]);
        kernel.Forward(model.weights.data(), fused, in);
        kernel.Backward(model.weights.data(), fused, in, nullptr, &grad);
        for (int l = 0; l < L; ++l) adam[l].Step(in.a[l].data(), grad[l].data());
      }
      for (int l = 0; l < L; ++l) in.eps[l].setZero();
      kernel.Forward(model.weights.data(), fused, in);
      out.row(t + 1) = kernel.output().col(t + 1).transpose().cast<double>();
    }
  }
  return spec.codec.DecodeExpectation(out);
}

}  // namespace

absl::StatusOr<Trajectory> PredictOneStepAhead(const Model& model, const Trajectory& truth,
                                               const LookAheadOptions& options) {
  const NetworkSpec& spec = model.spec;
  GLEAN_RETURN_IF_ERROR(CheckOptions(options));
  if (truth.rows() != spec.timesteps || truth.cols() != spec.codec.raw_dims()) {
    return absl::InvalidArgumentError(
        absl::StrCat("truth has shape [", truth.rows(), ", ", truth.cols(), "]; the model needs [",
                     spec.timesteps, ", ", spec.codec.raw_dims(), "]"));
  }
  absl::StatusOr<MatR<double>> enc = spec.codec.Encode(truth);
  if (!enc.ok()) return absl::InvalidArgumentError(absl::StrCat("truth: ", enc.status().message()));
  Trajectory predicted = model.kind == ModelKind::kGlean
                             ? GleanLookAhead(model, *enc, options)
                             : AutoregressiveLookAhead(model, model.kind, *enc, options);
  predicted.row(0) = truth.row(0);
  return predicted;
}

}  // namespace glean::models
