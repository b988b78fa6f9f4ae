// The autoregressive MTRNN of the paper's two baseline models (sec. 3.3, Fig. FW and SI): the
// forward model FM and the stochastic-initial-state model SI. (The paper says "closed loop" for
// a network fed its own output, as in "partially closed loop" training below; glean keeps "closed
// loop" for online control, experiments/arm_closed_loop.h.) Both are the PV-RNN's MTRNN
// (docs/numerics.md sec. 2.2: the same cell with its inner map Wh, the same per-dimension
// softmax output) that also reads a sensory input, the softmax-encoded frame, into its fastest
// layer; its own output is fed back as the next input. The forward pass, the loss and a
// hand-written BPTT for one shard of batch rows, batched so that every weight is a GEMM operand.
//
// The formatter leaves the equations line by line:
// clang-format off
// Steps s = 0..S-1, each with an input X_s and an output Y_s (C channels, encoded):
//   s^l_s = [l = 1] (X_s Win + bin) + [SI, s = 0] (z^l Wz^l + bz^l) + d^l_{s-1} Wcl^l + bcl^l
//           + [l < L] (d^{l+1}_{s-1} Whl^l + bhl^l)
//   u^l_s = s^l_s Wh^l + bh^l
//   h^l_s = (1 - 1/tau_l) h^l_{s-1} + u^l_s / tau_l,  d^l_s = tanh(h^l_s)
//   Y_s   = softmax per dim (d^1_s Wout + bout);  d_{-1} = h_{-1} = 0
//   X_s   = G_s + alpha (.) Y_{s-1}   (elementwise per channel; X_0 = G_0)
// G ("given") and alpha (per channel) say where the inputs come from:
//   FM training, S = T - 1, Y_s predicts frame s + 1: G_0 = frame 0; on the sensory channels
//     G_s = (1 - r) frame s, alpha = r (the partially closed loop, r = 0.9 in the paper); on the
//     motor channels G_s = frame s, alpha = 0 (the motor commands it is conditioned on).
//   SI training, S = T, Y_s reconstructs frame s: G_0 = 0, G_s = (1 - r) frame s - 1, alpha = r.
//   FM planning: G_0 = the initial frame; G_s = softmax(motor logits) on the motor channels;
//     alpha = 1 on the sensory channels (their predictions run closed loop), 0 on the motor ones.
//   SI planning: G = 0, alpha = 1 (fully closed loop).
//   FM online planning: as FM planning, but steps 1..forced_steps read the observed frames as G
//     with no feedback (the senses and the commands as they were).
// The gradient flows through the fed-back outputs (full BPTT through the loop).
// clang-format on
//
// SI's z: at s = 0 only, |z^l| = |d^l| units per layer, z = mu + sigma eps with
// sigma = exp(A[0:Z]), mu = tanh(A[Z:2Z]) from the adaptation variables of the initial latent
// (one per sequence in training, one per candidate in planning), and the unit-Gaussian prior
// N(0, I) of the PV-RNN's first step, weighted w_I (2 / Z_l) KL(q || p) with the reference's
// variance clipping inside the logs. No z after s = 0.
//
// Storage: batch row i at step s is row (or column) r = s*B + i. The stacked d and h are
// [S*B, Ntot]; per-channel values (X, G, Y, targets, gradients) are [C, S*B].
#ifndef GLEAN_MODELS_AUTOREGRESSIVE_KERNEL_H_
#define GLEAN_MODELS_AUTOREGRESSIVE_KERNEL_H_

#include <cmath>
#include <string>
#include <vector>

#include "models/eigen_types.h"
#include "models/kernel_shards.h"
#include "models/network_spec.h"
#include "models/stop_flag.h"

namespace glean::models {

// The steps S the network runs for a T-step sequence: T - 1 for FM (it predicts frames 1..T-1
// from frames 0..T-2), T for SI.
int AutoregressiveSteps(ModelKind kind, const NetworkSpec& spec);

// Where each weight tensor of an FM or SI network sits in the flat vector: Win bin; per layer
// [Wz bz (SI)] Wcl bcl [Whl bhl] Wh bh; then Wout bout. A value type.
class AutoregressiveLayout : public WeightLayout {
 public:
  // REQUIRES: kind is kFm or kSi.
  AutoregressiveLayout(ModelKind kind, const NetworkSpec& spec);

  int Win() const { return w_in_; }
  int bin() const { return b_in_; }

 private:
  int w_in_ = 0, b_in_ = 0;
};

// Products of weights that the passes use, computed once per weight update and shared by every
// shard. Owned by the caller; read-only during a pass.
template <typename S>
struct AutoregressiveFused {
  MatR<S> forward;   // [N, N]: stacked d_{s-1} -> h_s increment, [Wcl Wh | Whl Wh] / tau
  MatR<S> backward;  // its transpose
  RowVecX<S> decay;  // 1 - 1/tau per stacked unit (padding 0)
  RowVecX<S> inv_tau;
  RowVecX<S> bias_to_h;  // [N]: ((bcl + bhl + [l = 1] bin) Wh + bh) / tau, every step
  MatR<S> in_to_h;       // [C, N1]: Win Wh1 / tau1
  // When N1 <= 32: in_to_h and Wout^T with their columns padded to 32 with zeros, [C, 32], for
  // the per-step products with fixed-width rows.
  MatR<S> in_to_h32, out_t32;
  // SI, per layer: Wz Wh / tau [Z, N_l], Wz Wh [Z, N_l], bz Wh / tau [N_l] (step 0 only).
  std::vector<MatR<S>> z_to_h, z_to_u;
  std::vector<RowVecX<S>> bz_to_h;

  void Compute(ModelKind kind, const NetworkSpec& spec, const AutoregressiveLayout& layout,
               const S* weights);
};

// The inputs of one shard. Owned by the caller; constant during a pass.
template <typename S>
struct AutoregressiveInputs {
  int rows = 0;              // B
  MatR<S> given;             // [C, S*B]: G
  VecX<S> feedback;          // [C]: alpha
  MatR<S> weighted_target;   // [C, S*B]: the target of Y_s times the channel mask
  MatR<S> log_target;        // [C, S*B]: ln(target), 0 where the target is 0
  VecX<S> frame_weight;      // [S*B]: the weight of e_{n,s}
  std::vector<bool> scored;  // per step: whether the loss reads Y_s
  int forced_steps = 0;      // steps 1..forced_steps read G only (alpha = 0): observed frames
  std::vector<MatR<S>> a;    // SI, per layer [2 Z_l, B]: sigma pre-activations, then mu
  std::vector<MatR<S>> eps;  // SI, per layer [Z_l, B]
  // Once set, Forward and Backward may return between steps; their results are then unusable.
  const std::atomic<bool>* stop = nullptr;
};

// Sets one target value (channel c, column r) and its logarithm; a zero target has no log.
template <typename S>
void SetAutoregressiveTarget(AutoregressiveInputs<S>* in, int c, int r, S value) {
  in->weighted_target(c, r) = value;
  in->log_target(c, r) = value > 0 ? std::log(value) : S(0);
}

template <typename S>
using ArrayR = Eigen::Array<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Workspace and results of one shard. Owned by one thread at a time; not thread-safe.
// REQUIRES: every dim has the same number of bins Q, so that bin q of every dim (rows q, Q + q,
// ...) is one strided [D, columns] view and the per-dim softmax runs on D rows at once.
template <typename S>
class AutoregressiveKernel {
 public:
  AutoregressiveKernel(ModelKind kind, const NetworkSpec& spec, const AutoregressiveLayout& layout,
                       int rows);

  // The forward pass and the loss. REQUIRES: inputs.rows == rows(), shapes as documented.
  void Forward(const S* weights, const AutoregressiveFused<S>& fused,
               const AutoregressiveInputs<S>& in);

  // BPTT of the loss of the last Forward (once per Forward). Adds weight gradients to
  // `weight_grad` (flat, the layout's size; nullptr skips them, as planning does) and, for SI,
  // writes the A gradients to `a_grad` (per layer [2Z, B]; nullptr skips them). dL/dX for every
  // step is input_grad() afterwards.
  void Backward(const S* weights, const AutoregressiveFused<S>& fused,
                const AutoregressiveInputs<S>& in, S* weight_grad, std::vector<MatR<S>>* a_grad);

  int rows() const { return rows_; }
  int steps() const { return steps_; }
  const ShardLoss<S>& loss() const { return loss_; }
  // Softmax outputs Y as [C, S*B].
  const MatR<S>& output() const { return x_; }
  // dL/dX as [C, S*B], after Backward.
  const MatR<S>& input_grad() const { return gx_; }
  // Stacked d of all layers [S*B, StackedWidth].
  const MatR<S>& d() const { return d_; }
  // SI: unweighted KL(q||p) of the initial latent summed over units, [L, B].
  const MatR<S>& kl() const { return kl_; }

 private:
  // The softmax of step s's logits in x_ (with the logsumexp and, if scored, ln(target) - logit
  // kept for the loss).
  void OutputStep(const AutoregressiveInputs<S>& in, int s);
  // The loss and its logit gradient (into go_) on the columns [r0, r0 + n) of scored steps.
  void OutputLoss(const AutoregressiveInputs<S>& in, int r0, int n);
  void AddWeightGradients(const S* weights, const AutoregressiveInputs<S>& in, S* weight_grad);

  const ModelKind kind_;
  const NetworkSpec& spec_;
  const AutoregressiveLayout& layout_;
  int rows_, steps_, L_, N_, N1_, C_, D_, Q_;
  std::vector<MatR<S>> sq_, mq_, z_;  // SI, per layer [Z, B]
  MatR<S> h_;                         // [S*B, N]; dL/dh, then dL/du, in Backward
  MatR<S> d_;                         // [S*B, N]
  MatR<S> x_;                         // [C, S*B] softmax outputs Y
  MatR<S> go_;                        // [C, S*B] dL/dlogits
  MatR<S> gx_;                        // [C, S*B] dL/dX
  MatR<S> lr_;                        // [C, S*B] ln(target / Y) on scored steps
  ArrayR<S> lse_;                     // [D, S*B] logsumexp of every dim's logits
  MatR<S> fb_;                        // [C, B] scratch: the fed-back part of an input
  MatR<S> xin_;                       // [C, S*B] scratch: the inputs X, for dWin
  MatR<S> kl_;                        // [L, B]
  ArrayR<S> group_a_, group_b_;       // [D, S*B] scratch, one value per dim and column
  RowVecX<S> column_rec_;             // [S*B] reconstruction per column
  MatR<S> dd_;                        // [N, N]
  ShardLoss<S> loss_;
};

extern template struct AutoregressiveFused<float>;
extern template struct AutoregressiveFused<double>;
extern template class AutoregressiveKernel<float>;
extern template class AutoregressiveKernel<double>;

}  // namespace glean::models

#endif  // GLEAN_MODELS_AUTOREGRESSIVE_KERNEL_H_
