// Numerics that the PV-RNN kernel and the FM/SI kernel share: the reference's clipped logarithm
// (docs/numerics.md sec. 3), the clipped reconstruction ratio with its gradient mask, and the
// per-step product of the stacked MTRNN state with a fused recurrent matrix. Header-only
// templates on Eigen arrays; pure functions, thread-compatible.
#ifndef GLEAN_MODELS_KERNEL_MATH_H_
#define GLEAN_MODELS_KERNEL_MATH_H_

#include "models/eigen_types.h"
#include "models/network_spec.h"

namespace glean::models {

// The reference clips with llog(v) = ln(clip(v, 1e-4, 1e4)) both the reconstruction ratio and
// the variances inside the KL; TF's clip passes gradient only inside the range.
inline constexpr double kClipLo = 1e-4;
inline constexpr double kClipHi = 1e4;
inline constexpr double kLogClipLo = -9.210340371976184;  // ln(1e-4)
inline constexpr double kLogClipHi = 9.210340371976184;   // ln(1e4)

// 1 where v lies inside the clip range (where llog passes gradient), else 0.
template <typename A>
auto InClipRange(const A& v) {
  return ((v >= typename A::Scalar(kClipLo)) && (v <= typename A::Scalar(kClipHi)))
      .template cast<typename A::Scalar>();
}

// llog(v) = ln(clip(v, 1e-4, 1e4)).
template <typename A>
auto ClippedLog(const A& v) {
  using S = typename A::Scalar;
  return v.max(S(kClipLo)).min(S(kClipHi)).log();
}

// The softmax over the Q bins of the output channels, in place: bin(q) gives a writable array
// view of bin q's logits, every bin of one shape, and `max` and `sum` are workspaces of that
// shape. The largest logit is subtracted before exp. Writes the log-sum-exp of the logits to
// `lse` (which may be `max`), from which ln(target / x) = ln target - logit + lse follows without
// a logarithm of x. Where `lse` sits decides which elements Eigen's vectorised log computes, so
// callers keep it in place from one release to the next.
template <typename BinFn, typename Work, typename Lse>
void SoftmaxOverBins(int Q, const BinFn& bin, Work&& max, Work&& sum, Lse&& lse) {
  max = bin(0);
  for (int q = 1; q < Q; ++q) max = max.max(bin(q));
  sum.setZero();
  for (int q = 0; q < Q; ++q) {
    auto x = bin(q);
    x = (x - max).exp();
    sum += x;
  }
  lse = max + sum.log();
  sum = sum.inverse();
  for (int q = 0; q < Q; ++q) bin(q) *= sum;
}

// One bin of the reconstruction error e = sum target * ln clip(target / x), from the log ratio
// `lr` = ln(target / x) and the weighted target: adds its term to `rec` and sets `grad` to the
// weighted target where the ratio is unclipped, 0 where the clip stops the gradient.
template <typename LogRatio, typename Weighted, typename Grad, typename Rec>
void AddClippedRatioTerm(const LogRatio& lr, const Weighted& weighted, Grad&& grad, Rec&& rec) {
  using S = typename LogRatio::Scalar;
  grad = ((lr >= S(kLogClipLo)) && (lr <= S(kLogClipHi))).select(weighted, S(0));
  rec += weighted * lr.max(S(kLogClipLo)).min(S(kLogClipHi));
}

// The MTRNN recurrence's part of the fused weights, which both kernels share: layer l's own
// block Wcl Wh of `forward` (rows and columns of its units) and, below the top layer, the block
// Whl Wh from the layer above (its rows, l's columns); adds bhl to `bias`, the sum of the biases
// that enter before Wh. `forward` is scaled by FinishRecurrence once every layer is in.
template <typename S>
void AddRecurrenceBlocks(const NetworkSpec& spec, const WeightLayout& layout, int l, const S* w,
                         MatR<S>* forward, RowVecX<S>* bias) {
  const int off = spec.neuron_offset(l), n = spec.layers[l].neurons;
  const WeightLayout::Layer& ix = layout.layer(l);
  const auto Wh = WeightTensor(layout, w, ix.Wh);
  forward->block(off, off, n, n).noalias() = WeightTensor(layout, w, ix.Wcl) * Wh;
  if (l + 1 < spec.num_layers()) {
    const int up = spec.neuron_offset(l + 1), nu = spec.layers[l + 1].neurons;
    forward->block(up, off, nu, n).noalias() = WeightTensor(layout, w, ix.Whl) * Wh;
    *bias += WeightTensor(layout, w, ix.bhl).row(0);
  }
}

// After AddRecurrenceBlocks for every layer: 1/tau and 1 - 1/tau of every stacked unit (padding
// units keep the 0s they were given), `forward`'s columns scaled by 1/tau (the increment of h
// per step) and `backward` its transpose.
template <typename S>
void FinishRecurrence(const NetworkSpec& spec, MatR<S>* forward, MatR<S>* backward,
                      RowVecX<S>* inv_tau, RowVecX<S>* decay) {
  for (int l = 0; l < spec.num_layers(); ++l) {
    const int off = spec.neuron_offset(l), n = spec.layers[l].neurons;
    const S inv_tau_l = static_cast<S>(1.0 / spec.layers[l].tau);
    inv_tau->segment(off, n).setConstant(inv_tau_l);
    decay->segment(off, n).setConstant(S(1) - inv_tau_l);
  }
  forward->array().rowwise() *= inv_tau->array();
  *backward = forward->transpose();
}

// The MTRNN recurrence's part of layer l's weight gradients, which both kernels share: with dU
// the gradient on u (layer l's columns), d_du the block of d_{k-1}^T dU summed over steps for
// this layer's own d (rows off..off+n of `dd`) and the layer above's, and b_du = 1^T dU, adds
// Wcl^T d_du [+ Whl^T d'_du] to `dWh`, the gradients of Wcl bcl [Whl bhl] to `wg`, and bhl to
// `bias`. Returns db = b_du Wh^T, the gradient of every bias that enters before Wh.
template <typename S, typename DWh>
RowVecX<S> AddRecurrenceGradients(const NetworkSpec& spec, const WeightLayout& layout, int l,
                                  const MatR<S>& dd, const RowVecX<S>& b_du, const S* w, S* wg,
                                  DWh& dWh, RowVecX<S>* bias) {
  const int off = spec.neuron_offset(l), n = spec.layers[l].neurons;
  const WeightLayout::Layer& ix = layout.layer(l);
  const auto Wh = WeightTensor(layout, w, ix.Wh);
  const auto d_du = dd.block(off, off, n, n);
  dWh.noalias() += WeightTensor(layout, w, ix.Wcl).transpose() * d_du;
  WeightTensor(layout, wg, ix.Wcl).noalias() += d_du * Wh.transpose();
  RowVecX<S> db = b_du * Wh.transpose();
  WeightTensor(layout, wg, ix.bcl) += db;
  if (ix.Whl >= 0) {
    const int up = spec.neuron_offset(l + 1), nu = spec.layers[l + 1].neurons;
    const auto dup_du = dd.block(up, off, nu, n);
    dWh.noalias() += WeightTensor(layout, w, ix.Whl).transpose() * dup_du;
    WeightTensor(layout, wg, ix.Whl).noalias() += dup_du * Wh.transpose();
    WeightTensor(layout, wg, ix.bhl) += db;
    *bias += WeightTensor(layout, w, ix.bhl).row(0);
  }
  return db;
}

namespace kernel_internal {

// out[rows, NP] += lhs[rows, NP] * m[NP, NP], all row-major and contiguous, with a row of out
// held in registers across the whole product; the per-step products are too small for a general
// GEMM's packing to pay off.
template <int NP, typename S>
void AddProductFixed(const S* lhs, int rows, const S* m, S* out) {
  using Row = Eigen::Matrix<S, 1, NP>;
  const Eigen::Map<const Eigen::Matrix<S, NP, NP, Eigen::RowMajor>> mat(m);
  int i = 0;
  // Four rows at a time: independent accumulators hide the FMA latency. Every element is still
  // summed over k in the same order, so the result does not depend on the blocking.
  for (; i + 4 <= rows; i += 4) {
    Eigen::Map<Row> o0(out + i * NP), o1(out + (i + 1) * NP), o2(out + (i + 2) * NP),
        o3(out + (i + 3) * NP);
    Row a0 = o0, a1 = o1, a2 = o2, a3 = o3;
    const S* l = lhs + i * NP;
    for (int k = 0; k < NP; ++k) {
      const auto mk = mat.row(k);
      a0.noalias() += l[k] * mk;
      a1.noalias() += l[NP + k] * mk;
      a2.noalias() += l[2 * NP + k] * mk;
      a3.noalias() += l[3 * NP + k] * mk;
    }
    o0 = a0, o1 = a1, o2 = a2, o3 = a3;
  }
  for (; i < rows; ++i) {
    Eigen::Map<Row> o(out + i * NP);
    Row acc = o;
    const S* l = lhs + i * NP;
    for (int k = 0; k < NP; ++k) acc.noalias() += l[k] * mat.row(k);
    o = acc;
  }
}

}  // namespace kernel_internal

// out += lhs * m for one step's rows of the stacked state. REQUIRES: m is square, lhs and out
// have m.rows() columns and contiguous rows.
template <typename S, typename Out, typename Lhs>
void AddStackedProduct(const Lhs& lhs, const MatR<S>& m, Out out) {
  const int np = static_cast<int>(m.rows());
  if (np == 32) {
    kernel_internal::AddProductFixed<32>(lhs.data(), static_cast<int>(lhs.rows()), m.data(),
                                         out.data());
  } else if (np == 64) {
    kernel_internal::AddProductFixed<64>(lhs.data(), static_cast<int>(lhs.rows()), m.data(),
                                         out.data());
  } else {
    out.noalias() += lhs * m;
  }
}

}  // namespace glean::models

#endif  // GLEAN_MODELS_KERNEL_MATH_H_
