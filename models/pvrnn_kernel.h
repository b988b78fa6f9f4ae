// The PV-RNN's forward pass, loss and hand-written BPTT for one shard of batch rows
// (docs/numerics.md sec. 2-3), batched so that every weight is a GEMM operand.
//
// Batch row i at step k is column (or row) r = k*B + i. z comes from the posterior (A) at every
// step, as in training and planning; then z, the prior and the output do not feed the
// recurrence, so they are computed for all steps at once and only the stacked d of all layers is
// carried step by step. The stacked d and h are [T*B, Ntot] (one step = one contiguous block of
// rows); everything per z unit or per output channel is stored transposed, [units, T*B], so that
// the elementwise work and the per-group softmax run along contiguous rows of T*B values.
#ifndef GLEAN_MODELS_PVRNN_KERNEL_H_
#define GLEAN_MODELS_PVRNN_KERNEL_H_

#include <cmath>
#include <vector>

#include "models/eigen_types.h"
#include "models/kernel_shards.h"
#include "models/network_spec.h"
#include "models/stop_flag.h"

namespace glean::models {

// Products of weights that the passes use, computed once per weight update and shared by every
// shard. Owned by the caller; read-only during a pass.
template <typename S>
struct FusedWeights {
  // Stacked d_{k-1} (all layers) -> the h_k increment: M = [Wcl Wh | Whl Wh] scaled by 1/tau.
  MatR<S> forward;   // [Ntot, Ntot]
  MatR<S> backward;  // diag(1/tau) M^T, for dH_k -> dL/dd_{k-1}
  RowVecX<S> decay;  // 1 - 1/tau per stacked unit
  RowVecX<S> inv_tau;
  // Per layer: z -> h increment, Wz Wh / tau [Z, N]; the biases' part, ((bz + bcl + bhl) Wh + bh) /
  // tau.
  std::vector<MatR<S>> z_to_h;
  std::vector<RowVecX<S>> bias_to_h;
  // Per layer: Wz Wh [Z, N], for the gradient on z.
  std::vector<MatR<S>> z_to_u;
  // Per layer: the prior's maps side by side, [Wpm | Wps] [N, 2Z] and [bpm | bps].
  std::vector<MatR<S>> prior;
  std::vector<RowVecX<S>> prior_bias;

  void Compute(const NetworkSpec& spec, const ParamLayout& layout, const S* weights);
};

// The inputs of one shard. Owned by the caller; constant during a pass.
template <typename S>
struct ShardInputs {
  int rows = 0;                   // B
  std::vector<MatR<S>> a;         // per layer [2 Z_l, T*B]: sigma pre-activations, then mu
  std::vector<MatR<S>> eps;       // per layer [Z_l, T*B]: posterior noise
  MatR<S> weighted_target;        // [C, T*B]: target times the channel mask
  MatR<S> log_target;             // [C, T*B]: ln(target), 0 where the target is 0
  VecX<S> frame_weight;           // [T*B]: the weight of e_{n,k}; steps never scored are 0
  std::vector<int> scored_steps;  // steps whose output the loss reads, ascending
  // Once set, Forward and Backward may return between steps; their results are then unusable.
  const std::atomic<bool>* stop = nullptr;
};

// Sets one target value (channel c, column r) and its logarithm; a zero target has no log.
template <typename S>
void SetTarget(ShardInputs<S>* in, int c, int r, S value) {
  in->weighted_target(c, r) = value;
  in->log_target(c, r) = value > 0 ? std::log(value) : S(0);
}

// Workspace and results of one shard. Owned by one thread at a time; not thread-safe.
template <typename S>
class PvrnnKernel {
 public:
  PvrnnKernel(const NetworkSpec& spec, const ParamLayout& layout, int rows);

  // The forward pass and the loss. REQUIRES: inputs.rows == rows().
  void Forward(const S* weights, const FusedWeights<S>& fused, const ShardInputs<S>& inputs);

  // BPTT of the loss of the last Forward (once per Forward). Adds weight gradients to
  // `weight_grad` (flat, the layout's size; nullptr skips them, as planning does) and writes the A
  // gradients (per layer, the shape of inputs.a).
  void Backward(const S* weights, const FusedWeights<S>& fused, const ShardInputs<S>& inputs,
                S* weight_grad, std::vector<MatR<S>>* a_grad);

  int rows() const { return rows_; }
  const ShardLoss<S>& loss() const { return loss_; }
  // Softmax outputs as [T*B, C]; only rows of scored steps are filled.
  Eigen::Transpose<const MatR<S>> output() const { return x_.transpose(); }
  // Stacked d of all layers [T*B, StackedWidth] (padding columns are 0).
  const MatR<S>& d() const { return d_; }
  // Unweighted KL(q||p) summed over the units of each layer, as [T*B, L].
  Eigen::Transpose<const MatR<S>> kl() const { return kl_.transpose(); }

 private:
  void OutputLoss(const S* weights, const ShardInputs<S>& inputs, int r0, int n);
  // The weight gradients from dU (in h_) and the stored activations.
  void AddWeightGradients(const S* weights, S* weight_grad);

  const NetworkSpec& spec_;
  const ParamLayout& layout_;
  int rows_, T_, L_, N_, C_;
  // Per layer, [Z_l, T*B]: posterior sigma, mu, z.
  std::vector<MatR<S>> sq_, mq_, z_;
  // Per layer, [2 Z_l, T*B]: prior mu (top rows) and sigma (bottom rows).
  std::vector<MatR<S>> prior_;
  MatR<S> h_;        // [T*B, Ntot]; reused as dL/dh, then dL/du, in Backward
  MatR<S> d_;        // [T*B, Ntot]
  MatR<S> x_;        // [C, T*B] softmax outputs
  MatR<S> go_;       // [C, T*B] dLoss/dlogits
  MatR<S> lr_;       // [C, T*B] ln(target / x)
  MatR<S> kl_;       // [L, T*B]
  VecX<S> row_rec_;  // [T*B] reconstruction per row and step
  // Scratch.
  RowVecX<S> group_a_, group_b_, group_c_;  // [T*B]
  MatR<S> dd_;                              // [Ntot, Ntot]: d_{k-1}^T dU summed over steps
  MatR<S> dz_;                              // [max Z, T*B]
  MatR<S> prior_grad_;                      // [max N, 2 max Z]
  ShardLoss<S> loss_;
  // Complexity-term gradients per layer, [2Z, T*B]: on A, and on the prior logits.
  std::vector<MatR<S>> ga_kl_, gprior_;
};

extern template struct FusedWeights<float>;
extern template struct FusedWeights<double>;
extern template class PvrnnKernel<float>;
extern template class PvrnnKernel<double>;

}  // namespace glean::models

#endif  // GLEAN_MODELS_PVRNN_KERNEL_H_
