#include "models/pvrnn_kernel.h"

#include <cassert>
#include <cmath>

#include "models/kernel_math.h"

namespace glean::models {
namespace {

// Runs of consecutive scored steps, as [first row, row count) ranges.
template <typename F>
void ForScoredRanges(const std::vector<int>& steps, int rows_per_step, F&& f) {
  size_t i = 0;
  while (i < steps.size()) {
    size_t j = i + 1;
    while (j < steps.size() && steps[j] == steps[j - 1] + 1) ++j;
    f(steps[i] * rows_per_step, static_cast<int>(j - i) * rows_per_step);
    i = j;
  }
}

}  // namespace

template <typename S>
void FusedWeights<S>::Compute(const NetworkSpec& spec, const ParamLayout& layout, const S* w) {
  const int N = StackedWidth(spec), L = spec.num_layers();
  forward.setZero(N, N);
  decay.setZero(N);  // padding units stay 0
  inv_tau.setZero(N);
  z_to_h.resize(L);
  bias_to_h.resize(L);
  z_to_u.resize(L);
  prior.resize(L);
  prior_bias.resize(L);
  for (int l = 0; l < L; ++l) {
    const int n = spec.layers[l].neurons;
    const auto& ix = layout.layer(l);
    const auto Wh = WeightTensor(layout, w, ix.Wh);
    const S inv_tau_l = static_cast<S>(1.0 / spec.layers[l].tau);
    RowVecX<S> bias =
        WeightTensor(layout, w, ix.bz).row(0) + WeightTensor(layout, w, ix.bcl).row(0);
    AddRecurrenceBlocks(spec, layout, l, w, &forward, &bias);
    z_to_u[l].noalias() = WeightTensor(layout, w, ix.Wz) * Wh;
    const int z = spec.layers[l].z_units;
    prior[l].resize(n, 2 * z);
    prior[l] << WeightTensor(layout, w, ix.Wpm), WeightTensor(layout, w, ix.Wps);
    prior_bias[l].resize(2 * z);
    prior_bias[l] << WeightTensor(layout, w, ix.bpm).row(0), WeightTensor(layout, w, ix.bps).row(0);
    z_to_h[l] = z_to_u[l] * inv_tau_l;
    bias_to_h[l] = (bias * Wh + WeightTensor(layout, w, ix.bh).row(0)) * inv_tau_l;
  }
  FinishRecurrence(spec, &forward, &backward, &inv_tau, &decay);
}

template <typename S>
PvrnnKernel<S>::PvrnnKernel(const NetworkSpec& spec, const ParamLayout& layout, int rows)
    : spec_(spec),
      layout_(layout),
      rows_(rows),
      T_(spec.timesteps),
      L_(spec.num_layers()),
      N_(StackedWidth(spec)),
      C_(spec.codec.channels()) {
  const int TB = T_ * rows_;
  for (int l = 0; l < L_; ++l) {
    const int z = spec.layers[l].z_units;
    for (auto* v : {&sq_, &mq_, &z_}) v->emplace_back(z, TB);
    prior_.emplace_back(2 * z, TB);
    ga_kl_.emplace_back(2 * z, TB);
    gprior_.emplace_back(2 * z, TB);
  }
  h_.setZero(TB, N_);
  d_.setZero(TB, N_);
  x_.setZero(C_, TB);
  go_.setZero(C_, TB);
  lr_.setZero(C_, TB);
  kl_.resize(L_, TB);
  row_rec_.setZero(TB);
  group_a_.resize(TB);
  group_b_.resize(TB);
  group_c_.resize(TB);
  dd_.resize(N_, N_);
  int max_n = 0;
  for (const LayerSpec& l : spec.layers) max_n = std::max(max_n, l.neurons);
  prior_grad_.resize(max_n, 2 * spec.max_z());
  dz_.resize(spec.max_z(), TB);
  loss_.complexity.assign(L_, 0.0);
  loss_.row_loss.resize(rows_);
}

template <typename S>
void PvrnnKernel<S>::Forward(const S* w, const FusedWeights<S>& fused, const ShardInputs<S>& in) {
  assert(in.rows == rows_);
  const int B = rows_, m = (T_ - 1) * B;

  // Posterior and z for all steps; their part of h (with the biases) for all steps.
  for (int l = 0; l < L_; ++l) {
    const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l);
    sq_[l] = in.a[l].topRows(Z).array().exp();
    mq_[l] = in.a[l].bottomRows(Z).array().tanh();
    z_[l].array() = mq_[l].array() + sq_[l].array() * in.eps[l].array();
    auto h0 = h_.middleCols(off, spec_.layers[l].neurons);
    h0.noalias() = z_[l].transpose() * fused.z_to_h[l];
    h0.rowwise() += fused.bias_to_h[l];
  }

  // The recurrence: h_k = (1 - 1/tau) h_{k-1} + (1/tau) u_k, d_k = tanh(h_k); d_{-1} = h_{-1} = 0.
  for (int k = 0; k < T_; ++k) {
    if (StopRequested(in.stop)) return;
    auto hk = h_.middleRows(k * B, B);
    if (k > 0) {
      AddStackedProduct<S>(d_.middleRows((k - 1) * B, B), fused.forward, hk);
      hk.array() += h_.middleRows((k - 1) * B, B).array().rowwise() * fused.decay.array();
    }
    d_.middleRows(k * B, B) = hk.array().tanh();
  }

  // Prior: N(0, I) at k = 0, else from the same layer's d_{k-1}; the KL per step and layer.
  loss_.row_loss.setZero();
  for (int l = 0; l < L_; ++l) {
    const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l),
              n = spec_.layers[l].neurons;
    MatR<S>& prior = prior_[l];  // mu_p in the top Z rows, sigma_p in the bottom Z rows
    prior.topRows(Z).leftCols(B).setZero();
    prior.bottomRows(Z).leftCols(B).setOnes();
    auto logits = prior.rightCols(m);
    logits.noalias() = fused.prior[l].transpose() * d_.topRows(m).middleCols(off, n).transpose();
    logits.colwise() += fused.prior_bias[l].transpose();
    logits.topRows(Z) = logits.topRows(Z).array().tanh();
    logits.bottomRows(Z) = logits.bottomRows(Z).array().exp();
    const auto mp = prior.topRows(Z);
    const auto sp = prior.bottomRows(Z);

    // kappa = 1 + llog(vq) - llog(vp) - ((mq - mp)^2 + vq) / vp = -2 KL(q||p) per unit.
    const auto vq = sq_[l].array().square();
    const auto vp = sp.array().square();
    const auto diff = mq_[l].array() - mp.array();
    kl_.row(l) = (S(-0.5) * (S(1) + ClippedLog(vq) - ClippedLog(vp) - (diff.square() + vq) / vp))
                     .colwise()
                     .sum();
    // The weighted term is w (2 / Z) KL, with w_I at k = 0.
    const S first = static_cast<S>(spec_.w_init * 2.0 / Z),
            rest = static_cast<S>(spec_.layers[l].w * 2.0 / Z);
    Eigen::Map<const MatR<S>> kl_steps(kl_.row(l).data(), T_, B);
    const RowVecX<S> per_row =
        first * kl_steps.row(0) + rest * kl_steps.bottomRows(T_ - 1).colwise().sum();
    loss_.row_loss += per_row.transpose();
    loss_.complexity[l] = -static_cast<double>(per_row.sum());
  }

  // Output and reconstruction loss on the scored steps.
  row_rec_.setZero();
  ForScoredRanges(in.scored_steps, B, [&](int r0, int n) { OutputLoss(w, in, r0, n); });
  Eigen::Map<const MatR<S>> rec_steps(row_rec_.data(), T_, B);
  const RowVecX<S> rec_rows = rec_steps.colwise().sum();
  loss_.row_loss += rec_rows.transpose();
  loss_.reconstruction = static_cast<double>(rec_rows.sum());
}

template <typename S>
void PvrnnKernel<S>::OutputLoss(const S* w, const ShardInputs<S>& in, int r0, int n) {
  auto o = x_.middleCols(r0, n);
  o.noalias() = WeightTensor(layout_, w, layout_.Wout()).transpose() *
                d_.middleRows(r0, n).leftCols(spec_.layers[0].neurons).transpose();
  o.colwise() += WeightTensor(layout_, w, layout_.bout()).row(0).transpose();

  // Per dim, the Q bins are Q rows of n contiguous values; every step below is a row operation.
  auto gmax = group_a_.head(n).array();
  auto gsum = group_b_.head(n).array();
  auto rec = group_c_.head(n).array();
  const auto fw = in.frame_weight.segment(r0, n).transpose().array();
  rec.setZero();
  for (int j = 0; j < spec_.codec.raw_dims(); ++j) {
    const int c0 = spec_.codec.offset(j), Q = spec_.codec.dim(j).bins;
    auto x = x_.block(c0, r0, Q, n).array();
    auto log_ratio = lr_.block(c0, r0, Q, n).array();
    auto grad = go_.block(c0, r0, Q, n).array();
    const auto target = in.weighted_target.block(c0, r0, Q, n).array();
    const auto log_target = in.log_target.block(c0, r0, Q, n).array();
    // ln(target / x) = ln target - logit + logsumexp, its last term after the softmax.
    for (int q = 0; q < Q; ++q) log_ratio.row(q) = log_target.row(q) - x.row(q);
    const auto bin = [&](int q) { return x.row(q); };
    SoftmaxOverBins(Q, bin, gmax, gsum, gmax);  // gmax becomes the logsumexp

    // e = sum target * ln clip(target / x); the gradient passes only where the ratio is
    // unclipped: de/dlogit_q = -t_q [in_q] + x_q sum_q' t_q' [in_q'].
    gsum.setZero();
    for (int q = 0; q < Q; ++q) {
      log_ratio.row(q) += gmax;
      const auto lr = log_ratio.row(q);
      const auto weighted = target.row(q) * fw;
      AddClippedRatioTerm(lr, weighted, grad.row(q), rec);
      gsum += grad.row(q);
    }
    for (int q = 0; q < Q; ++q) grad.row(q) = x.row(q) * gsum - grad.row(q);
  }
  row_rec_.segment(r0, n).transpose().array() += rec;
}

template <typename S>
void PvrnnKernel<S>::Backward(const S* w, const FusedWeights<S>& fused, const ShardInputs<S>& in,
                              S* wg, std::vector<MatR<S>>* a_grad) {
  const int B = rows_, m = (T_ - 1) * B, N1 = spec_.layers[0].neurons;
  // h_ becomes dL/dh; it first collects the gradients on d that come from outside the recurrence.
  h_.setZero();

  // Output layer.
  ForScoredRanges(in.scored_steps, B, [&](int r0, int n) {
    const auto go = go_.middleCols(r0, n);
    const auto d1 = d_.middleRows(r0, n).leftCols(N1);
    h_.middleRows(r0, n).leftCols(N1).noalias() +=
        go.transpose() * WeightTensor(layout_, w, layout_.Wout()).transpose();
    if (wg == nullptr) return;
    WeightTensor(layout_, wg, layout_.Wout()).noalias() += d1.transpose() * go.transpose();
    WeightTensor(layout_, wg, layout_.bout()) += go.rowwise().sum().transpose();
  });

  // Complexity term: gradients on A and on the prior logits (the latter reach d_{k-1}).
  for (int l = 0; l < L_; ++l) {
    const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l),
              n = spec_.layers[l].neurons;
    const auto& ix = layout_.layer(l);
    const auto sq = sq_[l].array(), mq = mq_[l].array();
    const auto mp = prior_[l].topRows(Z).array(), sp = prior_[l].bottomRows(Z).array();
    const auto vq = sq.square();
    const auto vp = sp.square();
    const auto diff = mq - mp;
    MatR<S>& ga = ga_kl_[l];
    MatR<S>& gp = gprior_[l];
    // d(-w (1/Z) kappa), scaled per column by c = -w / Z below.
    ga.topRows(Z).array() = S(2) * InClipRange(vq) - S(2) * vq / vp;
    ga.bottomRows(Z).array() = S(-2) * diff / vp * (S(1) - mq.square());
    gp.topRows(Z).array() = S(2) * diff / vp * (S(1) - mp.square());
    gp.bottomRows(Z).array() = S(-2) * InClipRange(vp) + S(2) * (diff.square() + vq) / vp;
    ga.leftCols(B) *= static_cast<S>(-spec_.w_init / Z);
    ga.rightCols(m) *= static_cast<S>(-spec_.layers[l].w / Z);
    gp.rightCols(m) *= static_cast<S>(-spec_.layers[l].w / Z);

    // The prior logits [mu; sigma] = [Wpm | Wps]^T d_{k-1} + b, for steps k >= 1.
    const auto g_logits = gp.rightCols(m);
    const auto dprev = d_.topRows(m).middleCols(off, n);
    h_.topRows(m).middleCols(off, n).noalias() += g_logits.transpose() * fused.prior[l].transpose();
    if (wg == nullptr) continue;
    auto dw = prior_grad_.topRows(n).leftCols(2 * Z);
    dw.noalias() = dprev.transpose() * g_logits.transpose();
    WeightTensor(layout_, wg, ix.Wpm) += dw.leftCols(Z);
    WeightTensor(layout_, wg, ix.Wps) += dw.rightCols(Z);
    WeightTensor(layout_, wg, ix.bpm) += g_logits.topRows(Z).rowwise().sum().transpose();
    WeightTensor(layout_, wg, ix.bps) += g_logits.bottomRows(Z).rowwise().sum().transpose();
  }

  // BPTT through the recurrence: dH_k = (dL/dd_k) (1 - d_k^2) + (1 - 1/tau) dH_{k+1}, where
  // dL/dd_k also gets dH_{k+1} diag(1/tau) M^T.
  for (int k = T_ - 1; k >= 0; --k) {
    if (StopRequested(in.stop)) return;
    auto gk = h_.middleRows(k * B, B);
    if (k + 1 < T_) AddStackedProduct<S>(h_.middleRows((k + 1) * B, B), fused.backward, gk);
    gk.array() *= S(1) - d_.middleRows(k * B, B).array().square();
    if (k + 1 < T_)
      gk.array() += h_.middleRows((k + 1) * B, B).array().rowwise() * fused.decay.array();
  }
  h_.array().rowwise() *= fused.inv_tau.array();  // now dU = dL/du

  if (StopRequested(in.stop)) return;
  if (wg != nullptr) AddWeightGradients(w, wg);

  // dL/dz = dU (Wz Wh)^T, then through z = mu_q + sigma_q eps to A.
  for (int l = 0; l < L_; ++l) {
    const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l);
    auto dz = dz_.topRows(Z);
    dz.noalias() = fused.z_to_u[l] * h_.middleCols(off, spec_.layers[l].neurons).transpose();
    MatR<S>& ga = (*a_grad)[l];
    ga.topRows(Z).array() =
        ga_kl_[l].topRows(Z).array() + dz.array() * in.eps[l].array() * sq_[l].array();
    ga.bottomRows(Z).array() =
        ga_kl_[l].bottomRows(Z).array() + dz.array() * (S(1) - mq_[l].array().square());
  }
}

template <typename S>
void PvrnnKernel<S>::AddWeightGradients(const S* w, S* wg) {
  const int m = (T_ - 1) * rows_;
  // u = s Wh + bh with s = z Wz + d_{k-1} Wcl + d^{l+1}_{k-1} Whl + (bz + bcl + bhl). Every
  // weight gradient follows from the products of the inputs with dU, summed over steps:
  //   dWh = Wz^T (z^T dU) + Wcl^T (d^T dU) + Whl^T (d'^T dU) + b^T (1^T dU),
  //   dWz = (z^T dU) Wh^T, dWcl = (d^T dU) Wh^T, dWhl = (d'^T dU) Wh^T, db = (1^T dU) Wh^T.
  dd_.noalias() = d_.topRows(m).transpose() * h_.bottomRows(m);  // all layers at once
  const RowVecX<S> du_sum = h_.colwise().sum();
  for (int l = 0; l < L_; ++l) {
    const int off = spec_.neuron_offset(l), n = spec_.layers[l].neurons;
    const auto& ix = layout_.layer(l);
    const auto du = h_.middleCols(off, n);
    const auto Wh = WeightTensor(layout_, w, ix.Wh);
    const MatR<S> z_du = z_[l] * du;  // [Z, n]
    const RowVecX<S> b_du = du_sum.segment(off, n);
    RowVecX<S> bias =
        WeightTensor(layout_, w, ix.bz).row(0) + WeightTensor(layout_, w, ix.bcl).row(0);
    auto dWh = WeightTensor(layout_, wg, ix.Wh);
    dWh.noalias() += WeightTensor(layout_, w, ix.Wz).transpose() * z_du;
    WeightTensor(layout_, wg, ix.Wz).noalias() += z_du * Wh.transpose();
    const RowVecX<S> db = AddRecurrenceGradients(spec_, layout_, l, dd_, b_du, w, wg, dWh, &bias);
    WeightTensor(layout_, wg, ix.bz) += db;
    dWh.noalias() += bias.transpose() * b_du;
    WeightTensor(layout_, wg, ix.bh) += b_du;
  }
}

template struct FusedWeights<float>;
template struct FusedWeights<double>;
template class PvrnnKernel<float>;
template class PvrnnKernel<double>;

}  // namespace glean::models
