#include "models/pvrnn_kernel.h"

#include <cassert>
#include <cmath>

namespace glean::models {
namespace {

// The reference clips with llog(v) = ln(clip(v, 1e-4, 1e4)) both the reconstruction ratio and
// the variances inside the KL; TF's clip passes gradient only inside the range.
constexpr double kClipLo = 1e-4;
constexpr double kClipHi = 1e4;
constexpr double kLogClipLo = -9.210340371976184;  // ln(1e-4)
constexpr double kLogClipHi = 9.210340371976184;   // ln(1e4)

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
  const int N = spec.total_neurons(), L = spec.num_layers();
  forward.setZero(N, N);
  decay.resize(N);
  inv_tau.resize(N);
  for (int l = 0; l < L; ++l) {
    const int off = spec.neuron_offset(l), n = spec.layers[l].neurons;
    const auto& ix = layout.layer(l);
    const auto Wh = WeightTensor(layout, w, ix.Wh);
    forward.block(off, off, n, n).noalias() = WeightTensor(layout, w, ix.Wcl) * Wh;
    if (l + 1 < L) {
      const int up = spec.neuron_offset(l + 1), nu = spec.layers[l + 1].neurons;
      forward.block(up, off, nu, n).noalias() = WeightTensor(layout, w, ix.Whl) * Wh;
    }
    inv_tau.segment(off, n).setConstant(static_cast<S>(1.0 / spec.layers[l].tau));
    decay.segment(off, n).setConstant(static_cast<S>(1.0 - 1.0 / spec.layers[l].tau));
  }
  forward.array().rowwise() *= inv_tau.array();
  backward = forward.transpose();
}

template <typename S>
PvrnnKernel<S>::PvrnnKernel(const NetworkSpec& spec, const ParamLayout& layout, int rows)
    : spec_(spec),
      layout_(layout),
      rows_(rows),
      T_(spec.timesteps),
      L_(spec.num_layers()),
      N_(spec.total_neurons()),
      C_(spec.codec.channels()),
      Q_(spec.codec.dim(0).bins) {
  assert(spec.codec.uniform_bins());
  const int TB = T_ * rows_;
  for (int l = 0; l < L_; ++l) {
    const int z = spec.layers[l].z_units;
    for (auto* v : {&sq_, &mq_, &z_, &mp_, &sp_}) v->emplace_back(TB, z);
    ga_kl_.emplace_back(TB, 2 * z);
    gprior_.emplace_back(TB, 2 * z);
  }
  h_.resize(TB, N_);
  d_.resize(TB, N_);
  s_.resize(TB, N_);
  ds_.resize(TB, N_);
  dz_.resize(TB, spec.max_z());
  x_.setZero(TB, C_);
  go_.setZero(TB, C_);
  lr_.setZero(TB, C_);
  kl_.resize(TB, L_);
  row_rec_.setZero(TB);
  group_max_.resize(TB * spec.codec.raw_dims());
  group_sum_.resize(TB * spec.codec.raw_dims());
  group_w_.resize(TB * spec.codec.raw_dims());
  group_rows_.resize(TB, spec.codec.raw_dims());
  spread_rows_.resize(TB, C_);
  group_of_channel_.setZero(C_, spec.codec.raw_dims());
  for (int j = 0; j < spec.codec.raw_dims(); ++j) {
    group_of_channel_.block(spec.codec.offset(j), j, spec.codec.dim(j).bins, 1).setOnes();
  }
  loss_.complexity.assign(L_, 0.0);
  loss_.row_loss.resize(rows_);
}

template <typename S>
void PvrnnKernel<S>::Forward(const S* w, const FusedWeights<S>& fused, const ShardInputs<S>& in) {
  assert(in.rows == rows_);
  const int B = rows_, TB = T_ * B, m = (T_ - 1) * B;

  // Posterior and z for all steps; the z and bias part of the cell input, scaled into h units.
  for (int l = 0; l < L_; ++l) {
    const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l),
              n = spec_.layers[l].neurons;
    const auto& ix = layout_.layer(l);
    sq_[l] = in.a[l].leftCols(Z).array().exp();
    mq_[l] = in.a[l].middleCols(Z, Z).array().tanh();
    z_[l].array() = mq_[l].array() + sq_[l].array() * in.eps[l].array();

    auto s0 = s_.middleCols(off, n);
    s0.noalias() = z_[l] * WeightTensor(layout_, w, ix.Wz);
    RowVecX<S> bias =
        WeightTensor(layout_, w, ix.bz).row(0) + WeightTensor(layout_, w, ix.bcl).row(0);
    if (ix.bhl >= 0) bias += WeightTensor(layout_, w, ix.bhl).row(0);
    s0.rowwise() += bias;
    auto h0 = h_.middleCols(off, n);
    h0.noalias() = s0 * WeightTensor(layout_, w, ix.Wh);
    h0.rowwise() += WeightTensor(layout_, w, ix.bh).row(0);
    h0.array().rowwise() *= fused.inv_tau.segment(off, n).array();
  }

  // The recurrence: h_k = (1 - 1/tau) h_{k-1} + (1/tau) u_k, d_k = tanh(h_k); d_{-1} = h_{-1} = 0.
  for (int k = 0; k < T_; ++k) {
    auto hk = h_.middleRows(k * B, B);
    if (k > 0) {
      hk.noalias() += d_.middleRows((k - 1) * B, B) * fused.forward;
      hk.array() += h_.middleRows((k - 1) * B, B).array().rowwise() * fused.decay.array();
    }
    d_.middleRows(k * B, B) = hk.array().tanh();
  }

  // Prior: N(0, I) at k = 0, else from the same layer's d_{k-1}; the KL per step and layer.
  loss_.row_loss.setZero();
  for (int l = 0; l < L_; ++l) {
    const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l),
              n = spec_.layers[l].neurons;
    const auto& ix = layout_.layer(l);
    mp_[l].topRows(B).setZero();
    sp_[l].topRows(B).setOnes();
    const auto dprev = d_.topRows(m).middleCols(off, n);
    auto mp = mp_[l].bottomRows(m);
    auto sp = sp_[l].bottomRows(m);
    mp.noalias() = dprev * WeightTensor(layout_, w, ix.Wpm);
    mp.rowwise() += WeightTensor(layout_, w, ix.bpm).row(0);
    mp = mp.array().tanh();
    sp.noalias() = dprev * WeightTensor(layout_, w, ix.Wps);
    sp.rowwise() += WeightTensor(layout_, w, ix.bps).row(0);
    sp = sp.array().exp();

    const auto vq = sq_[l].array().square();
    const auto vp = sp_[l].array().square();
    const auto diff = mq_[l].array() - mp_[l].array();
    // kappa = 1 + llog(vq) - llog(vp) - ((mq - mp)^2 + vq) / vp = -2 KL(q||p) per unit.
    kl_.col(l) = (S(-0.5) * (S(1) + vq.max(S(kClipLo)).min(S(kClipHi)).log() -
                             vp.max(S(kClipLo)).min(S(kClipHi)).log() - (diff.square() + vq) / vp))
                     .rowwise()
                     .sum();
    const double wz = 2.0 / Z;  // the weighted term is w * (2 / Z) * KL
    double reg = 0;
    for (int r = 0; r < TB; ++r) {
      const double weight = (r < B ? spec_.w_init : spec_.layers[l].w) * wz;
      const double term = weight * kl_(r, l);
      reg -= term;
      loss_.row_loss[r % B] += static_cast<S>(term);
    }
    loss_.complexity[l] = reg;
  }

  // Output and reconstruction loss on the scored steps.
  row_rec_.setZero();
  ForScoredRanges(in.scored_steps, B, [&](int r0, int n) { OutputLoss(w, in, r0, n); });
  loss_.reconstruction = 0;
  for (int r = 0; r < TB; ++r) {
    loss_.reconstruction += row_rec_[r];
    loss_.row_loss[r % B] += row_rec_[r];
  }
}

template <typename S>
void PvrnnKernel<S>::OutputLoss(const S* w, const ShardInputs<S>& in, int r0, int n) {
  auto o = x_.middleRows(r0, n);
  o.noalias() = d_.middleRows(r0, n).leftCols(spec_.layers[0].neurons) *
                WeightTensor(layout_, w, layout_.Wout());
  o.rowwise() += WeightTensor(layout_, w, layout_.bout()).row(0);
  // exp() of logits this small neither overflows nor underflows float, so the softmax needs no
  // max subtraction and can run on whole rows; larger logits take the per-group stable path.
  if (o.cwiseAbs().maxCoeff() < S(60)) {
    OutputLossRows(in, r0, n);
  } else {
    OutputLossGroups(in, r0, n);
  }
}

template <typename S>
void PvrnnKernel<S>::OutputLossRows(const ShardInputs<S>& in, int r0, int n) {
  auto x = x_.middleRows(r0, n);
  auto log_ratio = lr_.middleRows(r0, n);
  auto grad = go_.middleRows(r0, n);
  auto group = group_rows_.topRows(n);  // [n, D] per-group sums
  auto spread = spread_rows_.topRows(n);  // [n, C] a per-group value in each of its bins
  log_ratio = in.log_target.middleRows(r0, n) - x;
  x = x.array().exp();
  group.noalias() = x * group_of_channel_;
  spread.noalias() = group * group_of_channel_.transpose();
  x.array() /= spread.array();
  spread.noalias() = group.array().log().matrix() * group_of_channel_.transpose();
  log_ratio += spread;  // + logsumexp of the group
  const auto weighted =
      in.weighted_target.middleRows(r0, n).array().colwise() * in.frame_weight.segment(r0, n).array();
  const auto lr = log_ratio.array();
  grad.array() = ((lr >= S(kLogClipLo)) && (lr <= S(kLogClipHi))).select(weighted, S(0));
  row_rec_.segment(r0, n) = (weighted * lr.max(S(kLogClipLo)).min(S(kLogClipHi))).rowwise().sum();
  group.noalias() = grad * group_of_channel_;
  spread.noalias() = group * group_of_channel_.transpose();
  grad.array() = x.array() * spread.array() - grad.array();
}

template <typename S>
void PvrnnKernel<S>::OutputLossGroups(const ShardInputs<S>& in, int r0, int n) {
  const int D = spec_.codec.raw_dims(), G = n * D;
  const Eigen::Index at = static_cast<Eigen::Index>(r0) * C_;

  // Each row of these views is one (row, dim) group of Q bins.
  Eigen::Map<MatR<S>> x(x_.data() + at, G, Q_);
  Eigen::Map<MatR<S>> log_ratio(lr_.data() + at, G, Q_);
  Eigen::Map<MatR<S>> grad(go_.data() + at, G, Q_);
  Eigen::Map<const MatR<S>> target(in.weighted_target.data() + at, G, Q_);
  Eigen::Map<const MatR<S>> log_target(in.log_target.data() + at, G, Q_);
  auto gmax = group_max_.head(G);
  auto gsum = group_sum_.head(G);
  auto gw = group_w_.head(G);

  // Softmax per group, and ln(target / x) = ln target - logit + logsumexp without forming x's log.
  gmax = x.rowwise().maxCoeff();
  log_ratio = log_target - x;
  x.array() = (x.array().colwise() - gmax.array()).exp();
  gsum = x.rowwise().sum();
  x.array().colwise() /= gsum.array();
  gmax.array() += gsum.array().log();
  log_ratio.array().colwise() += gmax.array();

  // e = sum target * ln clip(target / x); the gradient passes only where the ratio is unclipped:
  // de/dlogit_j = -t_j [in_j] + x_j sum_q t_q [in_q].
  for (int g = 0; g < G; ++g) gw[g] = in.frame_weight[r0 + g / D];
  const auto weighted = target.array().colwise() * gw.array();
  const auto lr = log_ratio.array();
  grad.array() = ((lr >= S(kLogClipLo)) && (lr <= S(kLogClipHi))).select(weighted, S(0));
  gsum = (weighted * lr.max(S(kLogClipLo)).min(S(kLogClipHi))).rowwise().sum();
  gmax = grad.rowwise().sum();
  grad.array() = x.array().colwise() * gmax.array() - grad.array();
  for (int g = 0; g < G; ++g) row_rec_[r0 + g / D] += gsum[g];
}

template <typename S>
void PvrnnKernel<S>::Backward(const S* w, const FusedWeights<S>& fused, const ShardInputs<S>& in,
                              S* wg, std::vector<MatR<S>>* a_grad) {
  const int B = rows_, TB = T_ * B, m = (T_ - 1) * B, N1 = spec_.layers[0].neurons;
  // h_ becomes dL/dh; it first collects the gradients on d that come from outside the recurrence.
  h_.setZero();

  // Output layer.
  ForScoredRanges(in.scored_steps, B, [&](int r0, int n) {
    const auto go = go_.middleRows(r0, n);
    const auto d1 = d_.middleRows(r0, n).leftCols(N1);
    h_.middleRows(r0, n).leftCols(N1).noalias() +=
        go * WeightTensor(layout_, w, layout_.Wout()).transpose();
    WeightTensor(layout_, wg, layout_.Wout()).noalias() += d1.transpose() * go;
    WeightTensor(layout_, wg, layout_.bout()) += go.colwise().sum();
  });

  // Complexity term: gradients on A and on the prior logits (the latter reach d_{k-1}).
  for (int l = 0; l < L_; ++l) {
    const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l),
              n = spec_.layers[l].neurons;
    const auto& ix = layout_.layer(l);
    const auto sq = sq_[l].array(), mq = mq_[l].array(), sp = sp_[l].array(), mp = mp_[l].array();
    const auto vq = sq.square();
    const auto vp = sp.square();
    const auto diff = mq - mp;
    MatR<S>& ga = ga_kl_[l];
    MatR<S>& gp = gprior_[l];
    // d(-w (1/Z) kappa): with c = -w / Z per row.
    ga.leftCols(Z).array() =
        S(2) * ((vq >= S(kClipLo)) && (vq <= S(kClipHi))).template cast<S>() - S(2) * vq / vp;
    ga.rightCols(Z).array() = S(-2) * diff / vp * (S(1) - mq.square());
    gp.leftCols(Z).array() = S(2) * diff / vp * (S(1) - mp.square());
    gp.rightCols(Z).array() =
        S(-2) * ((vp >= S(kClipLo)) && (vp <= S(kClipHi))).template cast<S>() +
        S(2) * (diff.square() + vq) / vp;
    ga.topRows(B) *= static_cast<S>(-spec_.w_init / Z);
    ga.bottomRows(m) *= static_cast<S>(-spec_.layers[l].w / Z);
    gp.bottomRows(m) *= static_cast<S>(-spec_.layers[l].w / Z);

    const auto g_mu = gp.bottomRows(m).leftCols(Z);
    const auto g_sigma = gp.bottomRows(m).rightCols(Z);
    const auto dprev = d_.topRows(m).middleCols(off, n);
    h_.topRows(m).middleCols(off, n).noalias() +=
        g_mu * WeightTensor(layout_, w, ix.Wpm).transpose();
    h_.topRows(m).middleCols(off, n).noalias() +=
        g_sigma * WeightTensor(layout_, w, ix.Wps).transpose();
    WeightTensor(layout_, wg, ix.Wpm).noalias() += dprev.transpose() * g_mu;
    WeightTensor(layout_, wg, ix.bpm) += g_mu.colwise().sum();
    WeightTensor(layout_, wg, ix.Wps).noalias() += dprev.transpose() * g_sigma;
    WeightTensor(layout_, wg, ix.bps) += g_sigma.colwise().sum();
  }

  // BPTT through the recurrence: dH_k = (dL/dd_k) (1 - d_k^2) + (1 - 1/tau) dH_{k+1}, where
  // dL/dd_k also gets dH_{k+1} diag(1/tau) M^T.
  for (int k = T_ - 1; k >= 0; --k) {
    auto gk = h_.middleRows(k * B, B);
    if (k + 1 < T_) gk.noalias() += h_.middleRows((k + 1) * B, B) * fused.backward;
    gk.array() *= S(1) - d_.middleRows(k * B, B).array().square();
    if (k + 1 < T_)
      gk.array() += h_.middleRows((k + 1) * B, B).array().rowwise() * fused.decay.array();
  }
  h_.array().rowwise() *= fused.inv_tau.array();  // now dL/du

  // Per layer: u = s Wh + bh, s = z Wz + d_{k-1} Wcl + d^{l+1}_{k-1} Whl + biases.
  for (int l = 0; l < L_; ++l) {
    const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l),
              n = spec_.layers[l].neurons;
    const auto& ix = layout_.layer(l);
    const auto du = h_.middleCols(off, n);
    auto s = s_.middleCols(off, n);  // holds z Wz + biases from Forward
    s.bottomRows(m).noalias() +=
        d_.topRows(m).middleCols(off, n) * WeightTensor(layout_, w, ix.Wcl);
    if (ix.Whl >= 0) {
      const int up = spec_.neuron_offset(l + 1), nu = spec_.layers[l + 1].neurons;
      s.bottomRows(m).noalias() +=
          d_.topRows(m).middleCols(up, nu) * WeightTensor(layout_, w, ix.Whl);
    }
    WeightTensor(layout_, wg, ix.Wh).noalias() += s.transpose() * du;
    WeightTensor(layout_, wg, ix.bh) += du.colwise().sum();
    auto ds = ds_.middleCols(off, n);
    ds.noalias() = du * WeightTensor(layout_, w, ix.Wh).transpose();
    const RowVecX<S> ds_sum = ds.colwise().sum();
    WeightTensor(layout_, wg, ix.bz) += ds_sum;
    WeightTensor(layout_, wg, ix.bcl) += ds_sum;
    WeightTensor(layout_, wg, ix.Wz).noalias() += z_[l].transpose() * ds;
    WeightTensor(layout_, wg, ix.Wcl).noalias() +=
        d_.topRows(m).middleCols(off, n).transpose() * ds.bottomRows(m);
    if (ix.Whl >= 0) {
      const int up = spec_.neuron_offset(l + 1), nu = spec_.layers[l + 1].neurons;
      WeightTensor(layout_, wg, ix.bhl) += ds_sum;
      WeightTensor(layout_, wg, ix.Whl).noalias() +=
          d_.topRows(m).middleCols(up, nu).transpose() * ds.bottomRows(m);
    }
    auto dz = dz_.leftCols(Z);
    dz.noalias() = ds * WeightTensor(layout_, w, ix.Wz).transpose();
    MatR<S>& ga = (*a_grad)[l];
    ga.leftCols(Z).array() =
        ga_kl_[l].leftCols(Z).array() + dz.array() * in.eps[l].array() * sq_[l].array();
    ga.rightCols(Z).array() =
        ga_kl_[l].rightCols(Z).array() + dz.array() * (S(1) - mq_[l].array().square());
  }
  (void)TB;
}

template struct FusedWeights<float>;
template struct FusedWeights<double>;
template class PvrnnKernel<float>;
template class PvrnnKernel<double>;

}  // namespace glean::models
