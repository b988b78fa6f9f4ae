#include "models/generator.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "models/noise.h"
#include "models/pvrnn_kernel.h"

namespace glean::models {

Generation GenerateWithNoise(const NetworkSpec& spec, const std::vector<float>& weights,
                             const std::vector<MatR<double>>& a,
                             const std::vector<MatR<double>>& eps_q,
                             const std::vector<MatR<double>>& eps_p, int posterior_steps) {
  const ParamLayout layout(spec);
  const std::vector<double> wd(weights.begin(), weights.end());
  const double* w = wd.data();
  const int T = spec.timesteps, L = spec.num_layers(), C = spec.codec.channels();
  const int B = static_cast<int>(a[0].rows()) / T;
  std::vector<MatR<double>> d(L), h(L), d_next(L), h_next(L);
  for (int l = 0; l < L; ++l) {
    d[l] = MatR<double>::Zero(B, spec.layers[l].neurons);
    h[l] = d[l];
  }
  Generation out;
  out.kl.resize(T * B, L);
  MatR<double> x(T * B, C);
  for (int k = 0; k < T; ++k) {
    for (int l = 0; l < L; ++l) {
      const auto& ix = layout.layer(l);
      const int Z = spec.layers[l].z_units;
      const double tau = spec.layers[l].tau;
      MatR<double> mp = MatR<double>::Zero(B, Z), sp = MatR<double>::Ones(B, Z);
      if (k > 0) {
        mp = ((d[l] * WeightTensor(layout, w, ix.Wpm)).rowwise() +
              WeightTensor(layout, w, ix.bpm).row(0))
                 .array()
                 .tanh();
        sp = ((d[l] * WeightTensor(layout, w, ix.Wps)).rowwise() +
              WeightTensor(layout, w, ix.bps).row(0))
                 .array()
                 .exp();
      }
      const auto ak = a[l].middleRows(k * B, B);
      const MatR<double> sq = ak.leftCols(Z).array().exp();
      const MatR<double> mq = ak.middleCols(Z, Z).array().tanh();
      const MatR<double> z =
          k < posterior_steps
              ? MatR<double>(mq.array() + sq.array() * eps_q[l].middleRows(k * B, B).array())
              : MatR<double>(mp.array() + sp.array() * eps_p[l].middleRows(k * B, B).array());
      // KL(q||p) per unit: ln(sp/sq) + (sq^2 + (mq-mp)^2) / (2 sp^2) - 1/2, with the reference's
      // variance clipping inside the logs.
      const auto clip = [](const auto& v) { return v.max(1e-4).min(1e4).log(); };
      out.kl.col(l).segment(k * B, B) =
          (-0.5 * (1.0 + clip(sq.array().square()) - clip(sp.array().square()) -
                   ((mq - mp).array().square() + sq.array().square()) / sp.array().square()))
              .rowwise()
              .sum();
      MatR<double> s =
          (z * WeightTensor(layout, w, ix.Wz)).rowwise() + WeightTensor(layout, w, ix.bz).row(0);
      s += (d[l] * WeightTensor(layout, w, ix.Wcl)).rowwise() +
           WeightTensor(layout, w, ix.bcl).row(0);
      if (l + 1 < L) {
        s += (d[l + 1] * WeightTensor(layout, w, ix.Whl)).rowwise() +
             WeightTensor(layout, w, ix.bhl).row(0);
      }
      const MatR<double> u =
          (s * WeightTensor(layout, w, ix.Wh)).rowwise() + WeightTensor(layout, w, ix.bh).row(0);
      h_next[l] = (1 - 1 / tau) * h[l] + (1 / tau) * u;
      d_next[l] = h_next[l].array().tanh();
    }
    std::swap(d, d_next);
    std::swap(h, h_next);
    MatR<double> o = (d[0] * WeightTensor(layout, w, layout.Wout())).rowwise() +
                     WeightTensor(layout, w, layout.bout()).row(0);
    for (int n = 0; n < B; ++n) {
      for (int j = 0; j < spec.codec.raw_dims(); ++j) {
        auto g = o.row(n).segment(spec.codec.offset(j), spec.codec.dim(j).bins).array();
        const Eigen::ArrayXd e = (g - g.maxCoeff()).exp();
        x.row(k * B + n).segment(spec.codec.offset(j), spec.codec.dim(j).bins) =
            (e / e.sum()).matrix().transpose();
      }
    }
  }
  for (int n = 0; n < B; ++n) {
    MatR<double> xn(T, C);
    for (int k = 0; k < T; ++k) xn.row(k) = x.row(k * B + n);
    out.trajectories.push_back(spec.codec.DecodeExpectation(xn));
    out.outputs.push_back(std::move(xn));
  }
  return out;
}

absl::StatusOr<Generation> Generate(const NetworkSpec& spec, const std::vector<float>& weights,
                                    const std::vector<MatR<float>>& trained_a, int sequences,
                                    const GenerationRequest& request) {
  const int T = spec.timesteps, L = spec.num_layers();
  // A PV-RNN's weights and A; an fm or si model has other tensors.
  if (static_cast<int>(weights.size()) != ParamLayout(spec).total() ||
      static_cast<int>(trained_a.size()) != L) {
    return absl::InvalidArgumentError(
        absl::StrCat("model: ", weights.size(), " weights and ", trained_a.size(),
                     " A tensors do not make a PV-RNN of this architecture (",
                     ParamLayout(spec).total(), " and ", L, "); generation needs a glean model"));
  }
  for (int l = 0; l < L; ++l) {
    if (trained_a[l].rows() != T * sequences || trained_a[l].cols() != 2 * spec.layers[l].z_units) {
      return absl::InvalidArgumentError(absl::StrCat(
          "model: A of layer ", l + 1, " is ", trained_a[l].rows(), " x ", trained_a[l].cols(),
          "; need ", T * sequences, " x ", 2 * spec.layers[l].z_units));
    }
  }
  if (request.mode != GenerationMode::kPosterior &&
      (request.samples < 1 || request.samples > 100000)) {
    return absl::InvalidArgumentError(
        absl::StrCat("samples = ", request.samples, "; need 1..100000"));
  }
  if (request.mode == GenerationMode::kTarget &&
      (request.target_sequence < 0 || request.target_sequence >= sequences)) {
    return absl::InvalidArgumentError(absl::StrCat("sequence = ", request.target_sequence,
                                                   "; the model has trained sequences 0..",
                                                   sequences - 1));
  }
  const int B = request.mode == GenerationMode::kPosterior ? sequences : request.samples;
  std::vector<MatR<double>> a(L), eps_q(L), eps_p(L);
  const CounterRng q = NoiseStream(request.seed, NoisePurpose::kPosterior, 0);
  const CounterRng p = NoiseStream(request.seed, NoisePurpose::kPrior, 0);
  for (int l = 0; l < L; ++l) {
    const int Z = spec.layers[l].z_units;
    a[l] = MatR<double>::Zero(T * B, 2 * Z);
    if (request.mode == GenerationMode::kPosterior) {
      a[l] = trained_a[l].cast<double>();
    } else if (request.mode == GenerationMode::kTarget) {
      for (int n = 0; n < B; ++n)
        a[l].row(n) = trained_a[l].row(request.target_sequence).cast<double>();
    }
    MatR<double> noise(Z, T * B);
    FillNormals(q, l, 0, B, T, &noise);
    eps_q[l] = noise.transpose();
    FillNormals(p, l, 0, B, T, &noise);
    eps_p[l] = noise.transpose();
  }
  const int posterior_steps = request.mode == GenerationMode::kPosterior ? T
                              : request.mode == GenerationMode::kTarget  ? 1
                                                                         : 0;
  return GenerateWithNoise(spec, weights, a, eps_q, eps_p, posterior_steps);
}

}  // namespace glean::models
