// Central finite differences in float64 against the hand-written BPTT, for every weight tensor
// and for A, on a small random three-layer network (so that every kind of connection occurs).
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "models/pvrnn_kernel.h"

namespace glean::models {
namespace {

constexpr int kRows = 2;

struct RandomSetup {
  NetworkSpec spec;
  std::unique_ptr<ParamLayout> layout;
  std::vector<double> weights;
  ShardInputs<double> inputs;

  RandomSetup(bool plan_form, double logit_scale) {
    spec.layers = {{5, 2, 2.0, 0.1}, {4, 1, 3.0, 0.05}, {3, 2, 5.0, 0.02}};
    spec.w_init = 0.03;
    spec.timesteps = 6;
    spec.codec = Codec({{"a", "", -1, 1, 0.3, 5}, {"b", "", 0, 10, 8, 5}});
    layout = std::make_unique<ParamLayout>(spec);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal(0, 0.6);
    std::uniform_real_distribution<double> unit(0, 1);
    weights.resize(layout->total());
    for (double& w : weights) w = normal(rng);
    // Large output weights give logits whose exp() would overflow float without the softmax's
    // max subtraction.
    const TensorSlot& wout = layout->slots()[layout->Wout()];
    for (int i = 0; i < wout.size(); ++i) weights[wout.offset + i] *= logit_scale;
    const int T = spec.timesteps;
    inputs.rows = kRows;
    for (const LayerSpec& l : spec.layers) {
      MatR<double> a(2 * l.z_units, T * kRows), eps(l.z_units, T * kRows);
      for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = normal(rng);
      for (Eigen::Index i = 0; i < eps.size(); ++i) eps.data()[i] = normal(rng);
      inputs.a.push_back(a);
      inputs.eps.push_back(eps);
    }
    Trajectory raw(T * kRows, 2);
    for (int r = 0; r < T * kRows; ++r) raw(r, 0) = -1 + 2 * unit(rng), raw(r, 1) = 10 * unit(rng);
    const MatR<double> target = spec.codec.Encode(raw)->transpose();
    inputs.weighted_target = target;
    inputs.log_target = target.array().log();
    inputs.frame_weight.resize(T * kRows);
    for (int k = 0; k < T; ++k) {
      for (int n = 0; n < kRows; ++n) {
        const bool scored = !plan_form || k == 0 || k == T - 1;
        inputs.frame_weight[k * kRows + n] =
            scored ? (plan_form ? 0.7 : 0.2 * (1 + (k + n) % 2)) : 0;
      }
      if (!plan_form || k == 0 || k == T - 1) inputs.scored_steps.push_back(k);
    }
    if (plan_form) {  // the goal frame gives only dim 1, as an arm goal gives only some dims
      inputs.weighted_target.rightCols(kRows).topRows(5).setZero();
    }
  }

  double Loss() {
    FusedWeights<double> fused;
    fused.Compute(spec, *layout, weights.data());
    PvrnnKernel<double> kernel(spec, *layout, kRows);
    kernel.Forward(weights.data(), fused, inputs);
    double total = kernel.loss().reconstruction;
    for (double r : kernel.loss().complexity) total -= r;
    return total;
  }
};

void CheckAllGradients(bool plan_form, double logit_scale = 1) {
  RandomSetup s(plan_form, logit_scale);
  FusedWeights<double> fused;
  fused.Compute(s.spec, *s.layout, s.weights.data());
  PvrnnKernel<double> kernel(s.spec, *s.layout, kRows);
  kernel.Forward(s.weights.data(), fused, s.inputs);
  std::vector<double> wg(s.layout->total(), 0.0);
  std::vector<MatR<double>> ag = s.inputs.a;
  kernel.Backward(s.weights.data(), fused, s.inputs, wg.data(), &ag);

  // Skipping the weight gradients, as planning does, leaves the A gradients as they are.
  {
    PvrnnKernel<double> lean(s.spec, *s.layout, kRows);
    lean.Forward(s.weights.data(), fused, s.inputs);
    std::vector<MatR<double>> ag_lean = s.inputs.a;
    lean.Backward(s.weights.data(), fused, s.inputs, nullptr, &ag_lean);
    for (size_t l = 0; l < ag.size(); ++l) EXPECT_EQ(ag_lean[l], ag[l]) << "layer " << l + 1;
  }

  const double h = 1e-6;
  auto check = [&](double* value, double analytic, const std::string& what) {
    const double old = *value;
    *value = old + h;
    const double plus = s.Loss();
    *value = old - h;
    const double minus = s.Loss();
    *value = old;
    const double numeric = (plus - minus) / (2 * h);
    EXPECT_NEAR(analytic, numeric, 1e-6 + 1e-5 * std::abs(numeric)) << what;
  };
  for (const TensorSlot& t : s.layout->slots()) {
    for (int i = 0; i < t.size(); ++i) {
      check(&s.weights[t.offset + i], wg[t.offset + i], t.name + "[" + std::to_string(i) + "]");
    }
  }
  for (size_t l = 0; l < s.inputs.a.size(); ++l) {
    for (Eigen::Index i = 0; i < s.inputs.a[l].size(); ++i) {
      check(&s.inputs.a[l].data()[i], ag[l].data()[i],
            "A layer " + std::to_string(l + 1) + " [" + std::to_string(i) + "]");
    }
  }
}

TEST(PvrnnGradientTest, TrainingFormMatchesFiniteDifferences) { CheckAllGradients(false); }

TEST(PvrnnGradientTest, PlanFormMatchesFiniteDifferences) { CheckAllGradients(true); }

TEST(PvrnnGradientTest, LargeLogitsMatchFiniteDifferences) {
  RandomSetup s(false, 40);
  FusedWeights<double> fused;
  fused.Compute(s.spec, *s.layout, s.weights.data());
  PvrnnKernel<double> kernel(s.spec, *s.layout, kRows);
  kernel.Forward(s.weights.data(), fused, s.inputs);
  ASSERT_TRUE(kernel.output().allFinite());
  const MatR<double> logits = (kernel.d().leftCols(s.spec.layers[0].neurons) *
                               WeightTensor(*s.layout, s.weights.data(), s.layout->Wout()))
                                  .rowwise() +
                              WeightTensor(*s.layout, s.weights.data(), s.layout->bout()).row(0);
  ASSERT_GT(logits.cwiseAbs().maxCoeff(), 60) << "the logits must be large enough to matter";
  CheckAllGradients(false, 40);
}

}  // namespace
}  // namespace glean::models
