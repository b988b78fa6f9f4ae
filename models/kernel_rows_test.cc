// A shard row's numbers are its own: the PV-RNN kernel's forward pass, loss and A gradients of a
// row alone (a shard of one row) and beside other rows agree to float32 rounding, on the arm
// network's shape (stacked width 64, 170 channels, T = 80) with control steps' targets (frames
// 0..t observed, the goal at T-1), rows at different frames as concurrent sessions are. A row
// reading another's numbers would be off by far more. Not bit for bit: the recurrence's product
// sums each element in one order whatever the rows (AddProductFixed), but Eigen's GEMM, which
// makes the others, picks its kernels and their accumulators by the matrix sizes; and over a
// control step's iterations Adam carries differences this small into different arm plans, so a
// step batched with other sessions' needs products whose rows do not depend on the batch.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "models/plan_frames.h"
#include "models/pvrnn_kernel.h"
#include "models/pvrnn_planner.h"
#include "models/reference_specs.h"

namespace glean::models {
namespace {

// One row's inputs: A and eps per layer [.., T], and its request's frames.
struct RowInputs {
  std::vector<MatR<float>> a, eps;
  PlanFrames frames;
};

RowInputs RandomRow(const NetworkSpec& spec, int observed, std::mt19937_64* rng) {
  std::normal_distribution<float> normal(0, 0.7f);
  std::uniform_real_distribution<double> value(-20, 110);
  const int T = spec.timesteps, D = spec.codec.raw_dims();
  auto frame = [&] {
    VecX<double> f(D);
    for (int j = 0; j < D; ++j) f[j] = value(*rng);
    return f;
  };
  VecX<double> goal(spec.goal_dims.size());
  for (Eigen::Index g = 0; g < goal.size(); ++g) goal[g] = value(*rng);
  RowInputs r;
  r.frames = *EncodePlanFrames(spec, frame(), goal, 0, {});
  for (int k = 1; k <= observed; ++k)
    EXPECT_TRUE(AddObservedFrame(spec, frame(), 0, &r.frames).ok());
  for (const LayerSpec& l : spec.layers) {
    MatR<float> a(2 * l.z_units, T), eps(l.z_units, T);
    for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = normal(*rng);
    for (Eigen::Index i = 0; i < eps.size(); ++i) eps.data()[i] = normal(*rng);
    r.a.push_back(a);
    r.eps.push_back(eps);
  }
  return r;
}

// What a shard of `rows` computes for them, per row: loss, outputs [T, C] and A gradients.
struct RowResults {
  std::vector<float> loss;
  std::vector<MatR<float>> output;
  std::vector<std::vector<MatR<float>>> a_grad;
};

RowResults RunShard(const NetworkSpec& spec, const ParamLayout& layout,
                    const std::vector<float>& weights, const FusedWeights<float>& fused,
                    const std::vector<const RowInputs*>& rows) {
  const int T = spec.timesteps, B = static_cast<int>(rows.size()), C = spec.codec.channels();
  ShardInputs<float> in;
  in.rows = B;
  for (const LayerSpec& l : spec.layers) {
    in.a.emplace_back(2 * l.z_units, T * B);
    in.eps.emplace_back(l.z_units, T * B);
  }
  // Targets: each row's own frames, laid out by the planner's own code for a one-row shard.
  in.weighted_target.setZero(C, T * B);
  in.log_target.setZero(C, T * B);
  in.frame_weight.setZero(T * B);
  std::vector<bool> scored(T, false);
  for (int i = 0; i < B; ++i) {
    ShardInputs<float> one;
    one.rows = 1;
    SetPvrnnPlanTargets(rows[i]->frames, T, &one);
    for (int k = 0; k < T; ++k) {
      in.weighted_target.col(k * B + i) = one.weighted_target.col(k);
      in.log_target.col(k * B + i) = one.log_target.col(k);
      in.frame_weight[k * B + i] = one.frame_weight[k];
    }
    for (int k : one.scored_steps) scored[k] = true;
    for (size_t l = 0; l < spec.layers.size(); ++l) {
      for (int k = 0; k < T; ++k) {
        in.a[l].col(k * B + i) = rows[i]->a[l].col(k);
        in.eps[l].col(k * B + i) = rows[i]->eps[l].col(k);
      }
    }
  }
  for (int k = 0; k < T; ++k) {
    if (scored[k]) in.scored_steps.push_back(k);
  }
  PvrnnKernel<float> kernel(spec, layout, B);
  kernel.Forward(weights.data(), fused, in);
  std::vector<MatR<float>> grad;
  for (const MatR<float>& a : in.a) grad.emplace_back(a.rows(), a.cols());
  kernel.Backward(weights.data(), fused, in, nullptr, &grad);
  RowResults out;
  for (int i = 0; i < B; ++i) {
    out.loss.push_back(kernel.loss().row_loss[i]);
    MatR<float> o(T, C);
    std::vector<MatR<float>> g;
    for (int k = 0; k < T; ++k) {
      // Unscored steps of a row hold whatever the shard left there; compare the scored ones.
      o.row(k) = in.frame_weight[k * B + i] != 0 ? RowVecX<float>(kernel.output().row(k * B + i))
                                                 : RowVecX<float>::Zero(C);
    }
    for (const MatR<float>& ga : grad) {
      MatR<float> gi(ga.rows(), T);
      for (int k = 0; k < T; ++k) gi.col(k) = ga.col(k * B + i);
      g.push_back(gi);
    }
    out.output.push_back(o);
    out.a_grad.push_back(g);
  }
  return out;
}

TEST(KernelRowsTest, ARowAloneAndBesideOthersAgreesToFloatRounding) {
  const NetworkSpec spec = ArmSpec();
  const ParamLayout layout(spec);
  std::mt19937_64 rng(11);
  std::normal_distribution<float> normal(0, 0.3f);
  std::vector<float> weights(layout.total());
  for (float& w : weights) w = normal(rng);
  FusedWeights<float> fused;
  fused.Compute(spec, layout, weights.data());
  // Rows at different frames of their episodes, as concurrent sessions are.
  std::vector<RowInputs> rows;
  for (int observed : {3, 0, 17, 40, 5}) rows.push_back(RandomRow(spec, observed, &rng));
  std::vector<const RowInputs*> all;
  for (const RowInputs& r : rows) all.push_back(&r);
  const RowResults together = RunShard(spec, layout, weights, fused, all);
  for (size_t i = 0; i < rows.size(); ++i) {
    const RowResults alone = RunShard(spec, layout, weights, fused, {&rows[i]});
    EXPECT_NEAR(alone.loss[0], together.loss[i], 1e-6 * std::abs(alone.loss[0])) << "row " << i;
    EXPECT_LT((alone.output[0] - together.output[i]).cwiseAbs().maxCoeff(), 1e-6) << "row " << i;
    for (size_t l = 0; l < spec.layers.size(); ++l) {
      const float scale = alone.a_grad[0][l].cwiseAbs().maxCoeff();
      EXPECT_LT((alone.a_grad[0][l] - together.a_grad[i][l]).cwiseAbs().maxCoeff(), 1e-5 * scale)
          << "row " << i << ", layer " << l;
    }
  }
}

}  // namespace
}  // namespace glean::models
