#include "models/autoregressive_kernel.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "models/kernel_math.h"

namespace glean::models {
namespace {

// Bin q of every dim, rows q, Q + q, ..., of the columns [c0, c0 + n) of a [D*Q, cols] row-major
// matrix, as a [D, n] array.
template <typename S>
using BinView = Eigen::Map<ArrayR<S>, 0, Eigen::OuterStride<>>;
template <typename S>
using ConstBinView = Eigen::Map<const ArrayR<S>, 0, Eigen::OuterStride<>>;
template <typename S>
BinView<S> Bins(MatR<S>& m, int q, int Q, int c0, int n) {
  const Eigen::Index cols = m.cols();
  return BinView<S>(m.data() + q * cols + c0, m.rows() / Q, n, Eigen::OuterStride<>(Q * cols));
}
template <typename S>
ConstBinView<S> Bins(const MatR<S>& m, int q, int Q, int c0, int n) {
  const Eigen::Index cols = m.cols();
  return ConstBinView<S>(m.data() + q * cols + c0, m.rows() / Q, n, Eigen::OuterStride<>(Q * cols));
}

// out[i, 0:32] += sum_c lhs[c, i] m[c, 0:32] for i < rows: lhs is [C, rows] with row stride
// `lhs_stride` (a block of a [C, S*B] matrix), m is [C, 32] contiguous, out rows have stride
// `out_stride`. Four rows of out are held in registers across the sum over c, which runs in the
// same order for every row. Eigen's GEMM would repack m at every step.
template <typename S>
void AddLhsTransposedProduct32(const S* lhs, Eigen::Index lhs_stride, int C, int rows, const S* m,
                               S* out, Eigen::Index out_stride) {
  using Row = Eigen::Matrix<S, 1, 32>;
  int i = 0;
  for (; i + 4 <= rows; i += 4) {
    Row a0 = Row::Zero(), a1 = Row::Zero(), a2 = Row::Zero(), a3 = Row::Zero();
    for (int c = 0; c < C; ++c) {
      const Eigen::Map<const Row> mc(m + c * 32);
      const S* l = lhs + c * lhs_stride + i;
      a0.noalias() += l[0] * mc;
      a1.noalias() += l[1] * mc;
      a2.noalias() += l[2] * mc;
      a3.noalias() += l[3] * mc;
    }
    Eigen::Map<Row>(out + i * out_stride) += a0;
    Eigen::Map<Row>(out + (i + 1) * out_stride) += a1;
    Eigen::Map<Row>(out + (i + 2) * out_stride) += a2;
    Eigen::Map<Row>(out + (i + 3) * out_stride) += a3;
  }
  for (; i < rows; ++i) {
    Row a = Row::Zero();
    for (int c = 0; c < C; ++c)
      a.noalias() += lhs[c * lhs_stride + i] * Eigen::Map<const Row>(m + c * 32);
    Eigen::Map<Row>(out + i * out_stride) += a;
  }
}

}  // namespace

int AutoregressiveSteps(ModelKind kind, const NetworkSpec& spec) {
  return kind == ModelKind::kFm ? spec.timesteps - 1 : spec.timesteps;
}

AutoregressiveLayout::AutoregressiveLayout(ModelKind kind, const NetworkSpec& spec) {
  assert(kind != ModelKind::kGlean);
  w_in_ = Add("Win", spec.codec.channels(), spec.layers[0].neurons);
  b_in_ = Add("bin", 1, spec.layers[0].neurons);
  for (int l = 0; l < spec.num_layers(); ++l) {
    Layer ix;
    if (kind == ModelKind::kSi) AddLatentInput(spec, l, &ix);
    AddRecurrence(spec, l, &ix);
    layers_.push_back(ix);
  }
  AddOutput(spec);
}

template <typename S>
void AutoregressiveFused<S>::Compute(ModelKind kind, const NetworkSpec& spec,
                                     const AutoregressiveLayout& layout, const S* w) {
  const int N = StackedWidth(spec), L = spec.num_layers();
  const bool si = kind == ModelKind::kSi;
  forward.setZero(N, N);
  decay.setZero(N);  // padding units stay 0
  inv_tau.setZero(N);
  bias_to_h.setZero(N);
  z_to_h.resize(si ? L : 0);
  z_to_u.resize(si ? L : 0);
  bz_to_h.resize(si ? L : 0);
  for (int l = 0; l < L; ++l) {
    const int off = spec.neuron_offset(l), n = spec.layers[l].neurons;
    const auto& ix = layout.layer(l);
    const auto Wh = WeightTensor(layout, w, ix.Wh);
    const S inv_tau_l = static_cast<S>(1.0 / spec.layers[l].tau);
    RowVecX<S> bias = WeightTensor(layout, w, ix.bcl).row(0);
    if (l == 0) {
      bias += WeightTensor(layout, w, layout.bin()).row(0);
      in_to_h.noalias() = WeightTensor(layout, w, layout.Win()) * Wh;
      in_to_h *= inv_tau_l;
    }
    AddRecurrenceBlocks(spec, layout, l, w, &forward, &bias);
    bias_to_h.segment(off, n) = (bias * Wh + WeightTensor(layout, w, ix.bh).row(0)) * inv_tau_l;
    if (si) {
      z_to_u[l].noalias() = WeightTensor(layout, w, ix.Wz) * Wh;
      z_to_h[l] = z_to_u[l] * inv_tau_l;
      bz_to_h[l] = (WeightTensor(layout, w, ix.bz).row(0) * Wh) * inv_tau_l;
    }
  }
  FinishRecurrence(spec, &forward, &backward, &inv_tau, &decay);
  const int C = spec.codec.channels(), N1 = spec.layers[0].neurons;
  if (N1 <= 32) {
    in_to_h32.setZero(C, 32);
    in_to_h32.leftCols(N1) = in_to_h;
    out_t32.setZero(C, 32);
    out_t32.leftCols(N1) = WeightTensor(layout, w, layout.Wout()).transpose();
  }
}

template <typename S>
AutoregressiveKernel<S>::AutoregressiveKernel(ModelKind kind, const NetworkSpec& spec,
                                              const AutoregressiveLayout& layout, int rows)
    : kind_(kind),
      spec_(spec),
      layout_(layout),
      rows_(rows),
      steps_(AutoregressiveSteps(kind, spec)),
      L_(spec.num_layers()),
      N_(StackedWidth(spec)),
      N1_(spec.layers[0].neurons),
      C_(spec.codec.channels()),
      D_(spec.codec.raw_dims()),
      Q_(spec.codec.dim(0).bins) {
  assert(spec.codec.uniform_bins());
  const int SB = steps_ * rows_;
  if (kind_ == ModelKind::kSi) {
    for (int l = 0; l < L_; ++l) {
      const int z = spec.layers[l].z_units;
      for (auto* v : {&sq_, &mq_, &z_}) v->emplace_back(z, rows_);
    }
  }
  h_.setZero(SB, N_);
  d_.setZero(SB, N_);
  x_.setZero(C_, SB);
  go_.setZero(C_, SB);
  gx_.setZero(C_, SB);
  xin_.setZero(C_, SB);
  lr_.setZero(C_, SB);
  lse_.setZero(D_, SB);
  fb_.setZero(C_, rows_);
  kl_.setZero(L_, rows_);
  group_a_.setZero(D_, SB);
  group_b_.setZero(D_, SB);
  column_rec_.setZero(SB);
  dd_.setZero(N_, N_);
  loss_.complexity.assign(L_, 0.0);
  loss_.row_loss.setZero(rows_);
}

template <typename S>
void AutoregressiveKernel<S>::Forward(const S* w, const AutoregressiveFused<S>& fused,
                                      const AutoregressiveInputs<S>& in) {
  assert(in.rows == rows_);
  assert(in.given.rows() == C_ && in.given.cols() == steps_ * rows_);
  const int B = rows_;
  const bool feedback = (in.feedback.array() != S(0)).any();
  const auto Wout = WeightTensor(layout_, w, layout_.Wout());
  const auto bout = WeightTensor(layout_, w, layout_.bout());

  // The given inputs' part of h at every step, with the biases.
  h_.leftCols(N1_).noalias() = in.given.transpose() * fused.in_to_h;
  h_.rightCols(N_ - N1_).setZero();
  h_.rowwise() += fused.bias_to_h;

  loss_.row_loss.setZero();
  loss_.complexity.assign(L_, 0.0);
  if (kind_ == ModelKind::kSi) {
    for (int l = 0; l < L_; ++l) {
      const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l),
                n = spec_.layers[l].neurons;
      sq_[l] = in.a[l].topRows(Z).array().exp();
      mq_[l] = in.a[l].bottomRows(Z).array().tanh();
      z_[l].array() = mq_[l].array() + sq_[l].array() * in.eps[l].array();
      auto h0 = h_.topRows(B).middleCols(off, n);
      h0.noalias() += z_[l].transpose() * fused.z_to_h[l];
      h0.rowwise() += fused.bz_to_h[l];
      // KL(q || N(0, I)) = -kappa / 2 per unit, kappa = 1 + llog(vq) - mu^2 - vq; weighted
      // w_I (2 / Z) as the PV-RNN's first step.
      const auto vq = sq_[l].array().square();
      kl_.row(l) =
          (S(-0.5) * (S(1) + ClippedLog(vq) - mq_[l].array().square() - vq)).colwise().sum();
      const RowVecX<S> per_row = static_cast<S>(spec_.w_init * 2.0 / Z) * kl_.row(l);
      loss_.row_loss += per_row.transpose();
      loss_.complexity[l] = -static_cast<double>(per_row.sum());
    }
  }

  for (int s = 0; s < steps_; ++s) {
    if (StopRequested(in.stop)) return;
    auto hs = h_.middleRows(s * B, B);
    if (s > 0) {
      if (feedback && s > in.forced_steps) {
        fb_.noalias() = in.feedback.asDiagonal() * x_.middleCols((s - 1) * B, B);
        if (N1_ <= 32) {  // the padding columns add 0 to layer 2's units
          AddLhsTransposedProduct32(fb_.data(), fb_.cols(), C_, B, fused.in_to_h32.data(),
                                    hs.data(), h_.cols());
        } else {
          hs.leftCols(N1_).noalias() += fb_.transpose() * fused.in_to_h;
        }
      }
      AddStackedProduct<S>(d_.middleRows((s - 1) * B, B), fused.forward, hs);
      hs.array() += h_.middleRows((s - 1) * B, B).array().rowwise() * fused.decay.array();
    }
    d_.middleRows(s * B, B) = hs.array().tanh();
    auto o = x_.middleCols(s * B, B);
    o.noalias() = Wout.transpose() * d_.middleRows(s * B, B).leftCols(N1_).transpose();
    o.colwise() += bout.row(0).transpose();
    OutputStep(in, s);
  }

  // The loss on runs of consecutive scored steps.
  column_rec_.setZero();
  for (int s = 0; s < steps_;) {
    int e = s;
    while (e < steps_ && in.scored[e] == in.scored[s]) ++e;
    if (in.scored[s]) {
      OutputLoss(in, s * B, (e - s) * B);
    } else {
      go_.middleCols(s * B, (e - s) * B).setZero();
    }
    s = e;
  }
  Eigen::Map<const MatR<S>> rec_steps(column_rec_.data(), steps_, B);
  const RowVecX<S> rec_rows = rec_steps.colwise().sum();
  loss_.row_loss += rec_rows.transpose();
  loss_.reconstruction = static_cast<double>(rec_rows.sum());
}

template <typename S>
void AutoregressiveKernel<S>::OutputStep(const AutoregressiveInputs<S>& in, int s) {
  const int B = rows_, r0 = s * B, Q = Q_;
  // Softmax over the bins of every dim at once; ln(target / x) = ln target - logit + logsumexp,
  // its last term added in OutputLoss.
  auto gmax = group_a_.leftCols(B);
  auto gsum = group_b_.leftCols(B);
  if (in.scored[s]) {
    for (int q = 0; q < Q; ++q)
      Bins(lr_, q, Q, r0, B) = Bins(in.log_target, q, Q, r0, B) - Bins(x_, q, Q, r0, B);
  }
  const auto bin = [&](int q) { return Bins(x_, q, Q, r0, B); };
  SoftmaxOverBins(Q, bin, gmax, gsum, lse_.middleCols(r0, B));
}

template <typename S>
void AutoregressiveKernel<S>::OutputLoss(const AutoregressiveInputs<S>& in, int r0, int n) {
  const int Q = Q_;
  // e = sum target * ln clip(target / x); the gradient passes only where the ratio is unclipped:
  // de/dlogit_q = -t_q [in_q] + x_q sum_q' t_q' [in_q'].
  auto gsum = group_a_.leftCols(n);
  auto rec = group_b_.leftCols(n);
  const auto fw = in.frame_weight.segment(r0, n).transpose().array();
  const auto lse = lse_.middleCols(r0, n);
  gsum.setZero();
  rec.setZero();
  for (int q = 0; q < Q; ++q) {
    auto lr = Bins(lr_, q, Q, r0, n);
    lr += lse;
    const auto weighted = Bins(in.weighted_target, q, Q, r0, n).rowwise() * fw;
    auto grad = Bins(go_, q, Q, r0, n);
    AddClippedRatioTerm(lr, weighted, grad, rec);
    gsum += grad;
  }
  for (int q = 0; q < Q; ++q) {
    auto grad = Bins(go_, q, Q, r0, n);
    grad = Bins(x_, q, Q, r0, n) * gsum - grad;
  }
  column_rec_.segment(r0, n) = rec.colwise().sum().matrix();
}

template <typename S>
void AutoregressiveKernel<S>::Backward(const S* w, const AutoregressiveFused<S>& fused,
                                       const AutoregressiveInputs<S>& in, S* wg,
                                       std::vector<MatR<S>>* a_grad) {
  const int B = rows_;
  const bool feedback = (in.feedback.array() != S(0)).any();
  const auto Wout = WeightTensor(layout_, w, layout_.Wout());
  // h_ becomes dL/dh, step by step from the last: the output (with what the fed-back output
  // contributes to the next input) and the recurrence.
  for (int s = steps_ - 1; s >= 0; --s) {
    if (StopRequested(in.stop)) return;
    auto go = go_.middleCols(s * B, B);
    if (s + 1 < steps_ && s + 1 > in.forced_steps && feedback) {
      // dL/dY_s = alpha dL/dX_{s+1}, through the softmax of each dim:
      // dL/dlogit_q += y_q (f_q - sum_q' y_q' f_q').
      fb_.noalias() = in.feedback.asDiagonal() * gx_.middleCols((s + 1) * B, B);
      auto dot = group_a_.leftCols(B);
      dot.setZero();
      for (int q = 0; q < Q_; ++q) dot += Bins(x_, q, Q_, s * B, B) * Bins(fb_, q, Q_, 0, B);
      for (int q = 0; q < Q_; ++q) {
        Bins(go_, q, Q_, s * B, B) += Bins(x_, q, Q_, s * B, B) * (Bins(fb_, q, Q_, 0, B) - dot);
      }
    }
    auto gs = h_.middleRows(s * B, B);
    gs.setZero();
    if (N1_ <= 32) {
      AddLhsTransposedProduct32(go.data(), go_.cols(), C_, B, fused.out_t32.data(), gs.data(),
                                h_.cols());
    } else {
      gs.leftCols(N1_).noalias() = go.transpose() * Wout.transpose();
    }
    if (s + 1 < steps_) AddStackedProduct<S>(h_.middleRows((s + 1) * B, B), fused.backward, gs);
    gs.array() *= S(1) - d_.middleRows(s * B, B).array().square();
    if (s + 1 < steps_)
      gs.array() += h_.middleRows((s + 1) * B, B).array().rowwise() * fused.decay.array();
    gx_.middleCols(s * B, B).noalias() = fused.in_to_h * gs.leftCols(N1_).transpose();
  }
  h_.array().rowwise() *= fused.inv_tau.array();  // now dU = dL/du

  if (StopRequested(in.stop)) return;
  if (wg != nullptr) AddWeightGradients(w, in, wg);

  if (kind_ != ModelKind::kSi || a_grad == nullptr) return;
  // dL/dz = dU_0 (Wz Wh)^T, through z = mu + sigma eps to A, plus the KL term's gradient.
  for (int l = 0; l < L_; ++l) {
    const int Z = spec_.layers[l].z_units, off = spec_.neuron_offset(l),
              n = spec_.layers[l].neurons;
    const MatR<S> dz = fused.z_to_u[l] * h_.topRows(B).middleCols(off, n).transpose();  // [Z, B]
    const auto sq = sq_[l].array(), mq = mq_[l].array();
    const auto vq = sq.square();
    const S c = static_cast<S>(-spec_.w_init / Z);
    MatR<S>& ga = (*a_grad)[l];
    ga.topRows(Z).array() =
        c * (S(2) * InClipRange(vq) - S(2) * vq) + dz.array() * in.eps[l].array() * sq;
    ga.bottomRows(Z).array() =
        c * (S(-2) * mq * (S(1) - mq.square())) + dz.array() * (S(1) - mq.square());
  }
}

template <typename S>
void AutoregressiveKernel<S>::AddWeightGradients(const S* w, const AutoregressiveInputs<S>& in,
                                                 S* wg) {
  const int B = rows_, m = (steps_ - 1) * B;
  // The output layer, over every step at once.
  WeightTensor(layout_, wg, layout_.Wout()).noalias() +=
      d_.leftCols(N1_).transpose() * go_.transpose();
  WeightTensor(layout_, wg, layout_.bout()) += go_.rowwise().sum().transpose();
  // u = s Wh + bh with s = X Win + [SI, step 0] z Wz + d_{s-1} Wcl + d^{l+1}_{s-1} Whl + biases:
  // every weight gradient follows from the products of the inputs with dU, summed over steps.
  xin_ = in.given;
  // Steps 1..forced_steps read no feedback.
  const int fed = std::max(0, m - in.forced_steps * B);
  if ((in.feedback.array() != S(0)).any() && fed > 0)
    xin_.rightCols(fed).noalias() += in.feedback.asDiagonal() * x_.middleCols(m - fed, fed);
  const MatR<S> x_du = xin_ * h_.leftCols(N1_);  // [C, N1]
  if (m > 0) {
    dd_.noalias() = d_.topRows(m).transpose() * h_.bottomRows(m);
  } else {
    dd_.setZero();
  }
  const RowVecX<S> du_sum = h_.colwise().sum();
  for (int l = 0; l < L_; ++l) {
    const int off = spec_.neuron_offset(l), n = spec_.layers[l].neurons;
    const auto& ix = layout_.layer(l);
    const auto du = h_.middleCols(off, n);
    const auto Wh = WeightTensor(layout_, w, ix.Wh);
    const RowVecX<S> b_du = du_sum.segment(off, n);
    RowVecX<S> bias = WeightTensor(layout_, w, ix.bcl).row(0);
    auto dWh = WeightTensor(layout_, wg, ix.Wh);
    const RowVecX<S> db = AddRecurrenceGradients(spec_, layout_, l, dd_, b_du, w, wg, dWh, &bias);
    if (l == 0) {
      dWh.noalias() += WeightTensor(layout_, w, layout_.Win()).transpose() * x_du;
      WeightTensor(layout_, wg, layout_.Win()).noalias() += x_du * Wh.transpose();
      WeightTensor(layout_, wg, layout_.bin()) += db;
      bias += WeightTensor(layout_, w, layout_.bin()).row(0);
    }
    if (ix.Wz >= 0) {
      const auto du0 = du.topRows(B);
      const MatR<S> z_du = z_[l] * du0;  // [Z, n]
      const RowVecX<S> du0_sum = du0.colwise().sum();
      dWh.noalias() += WeightTensor(layout_, w, ix.Wz).transpose() * z_du;
      dWh.noalias() += WeightTensor(layout_, w, ix.bz).transpose() * du0_sum;
      WeightTensor(layout_, wg, ix.Wz).noalias() += z_du * Wh.transpose();
      WeightTensor(layout_, wg, ix.bz) += du0_sum * Wh.transpose();
    }
    dWh.noalias() += bias.transpose() * b_du;
    WeightTensor(layout_, wg, ix.bh) += b_du;
  }
}

template struct AutoregressiveFused<float>;
template struct AutoregressiveFused<double>;
template class AutoregressiveKernel<float>;
template class AutoregressiveKernel<double>;

}  // namespace glean::models
