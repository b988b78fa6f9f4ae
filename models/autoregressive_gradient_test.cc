// Central finite differences in float64 against the hand-written BPTT of the autoregressive MTRNN
// (FM and SI), for every weight tensor, for the inputs (so the fed-back outputs of the partially
// closed loop), for SI's initial A and for FM's motor logits, on a small random three-layer
// network, in the training form and in the plan forms.
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "models/autoregressive_kernel.h"
#include "models/motor_inputs.h"

namespace glean::models {
namespace {

constexpr int kRows = 2;

// kOnline: the plan form of online planning, with frames 1..2 observed: SI scores them too, FM
// reads them as its inputs with no feedback (forced steps).
enum class Form { kTraining, kPlan, kOnline };
constexpr int kObservedFrames = 2;

struct RandomSetup {
  ModelKind kind;
  NetworkSpec spec;
  std::unique_ptr<AutoregressiveLayout> layout;
  std::vector<double> weights;
  AutoregressiveInputs<double> inputs;
  std::vector<int> motor_dims = {0};  // FM plan form: dim 0 is the motor input
  MatR<double> motor_logits;          // FM plan form: u, [motor dims, S*B]
  int S = 0;

  RandomSetup(ModelKind k, Form form, double logit_scale) : kind(k) {
    const bool si = kind == ModelKind::kSi;
    spec.layers = {{5, si ? 5 : 0, 2.0, 0}, {4, si ? 4 : 0, 3.0, 0}, {3, si ? 3 : 0, 5.0, 0}};
    spec.w_init = si ? 0.3 : 0;
    spec.timesteps = 6;
    spec.codec = Codec({{"a", "", -1, 1, 0.3, 4}, {"b", "", 0, 10, 8, 4}, {"c", "", 0, 1, 0.1, 4}});
    spec.goal_dims = {1, 2};
    EXPECT_TRUE(spec.Validate(kind).ok()) << spec.Validate(kind);
    layout = std::make_unique<AutoregressiveLayout>(kind, spec);
    S = AutoregressiveSteps(kind, spec);
    const int C = spec.codec.channels(), SB = S * kRows;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> normal(0, 0.6);
    std::uniform_real_distribution<double> unit(0, 1);
    weights.resize(layout->total());
    for (double& w : weights) w = normal(rng);
    const TensorSlot& wout = layout->slots()[layout->Wout()];
    for (int i = 0; i < wout.size(); ++i) weights[wout.offset + i] *= logit_scale;

    Trajectory raw(SB, 3);
    for (int r = 0; r < SB; ++r)
      raw(r, 0) = -1 + 2 * unit(rng), raw(r, 1) = 10 * unit(rng), raw(r, 2) = unit(rng);
    const MatR<double> target = spec.codec.Encode(raw)->transpose();
    inputs.rows = kRows;
    inputs.weighted_target = target;
    inputs.log_target = target.array().log();
    inputs.frame_weight.resize(SB);
    inputs.scored.assign(S, true);
    inputs.given.setZero(C, SB);
    inputs.feedback.resize(C);
    if (form == Form::kTraining) {
      // The partially closed loop: X_s = 0.3 given frame + 0.7 Y_{s-1}; a full first input.
      inputs.feedback.setConstant(0.7);
      inputs.given = 0.3 * spec.codec.Encode(raw.bottomRows(SB))->transpose();
      inputs.given.leftCols(kRows) /= 0.3;
      for (int r = 0; r < SB; ++r) inputs.frame_weight[r] = 0.2 * (1 + r % 3);
    } else {
      inputs.frame_weight.setConstant(0.7);
      for (int s = 1; s + 1 < S; ++s) inputs.scored[s] = si ? false : true;
      if (!si) {
        for (int s = 0; s + 1 < S; ++s) inputs.scored[s] = false;
        // FM: dims 1 and 2 run closed loop, dim 0 comes from the motor logits.
        inputs.feedback.setOnes();
        inputs.feedback.head(4).setZero();
        inputs.given.leftCols(kRows) = target.leftCols(kRows);
        motor_logits.resize(1, SB);
        for (Eigen::Index i = 0; i < motor_logits.size(); ++i) motor_logits.data()[i] = normal(rng);
        SetMotorInputs(spec.codec, motor_dims, motor_logits, kRows, &inputs.given);
      } else {
        inputs.feedback.setOnes();
      }
      // The goal frame gives only dims 1 and 2.
      inputs.weighted_target.rightCols(kRows).topRows(4).setZero();
      if (form == Form::kOnline && si) {
        for (int s = 1; s <= kObservedFrames; ++s) inputs.scored[s] = true;
      } else if (form == Form::kOnline) {
        inputs.forced_steps = kObservedFrames;
        inputs.given.middleCols(kRows, kObservedFrames * kRows) =
            target.middleCols(kRows, kObservedFrames * kRows);
        SetMotorInputs(spec.codec, motor_dims, motor_logits, kRows, &inputs.given);
      }
    }
    if (si) {
      for (const LayerSpec& l : spec.layers) {
        MatR<double> a(2 * l.z_units, kRows), eps(l.z_units, kRows);
        for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = normal(rng);
        for (Eigen::Index i = 0; i < eps.size(); ++i) eps.data()[i] = normal(rng);
        inputs.a.push_back(a);
        inputs.eps.push_back(eps);
      }
    }
  }

  double Loss() {
    if (motor_logits.size() > 0)
      SetMotorInputs(spec.codec, motor_dims, motor_logits, kRows, &inputs.given);
    AutoregressiveFused<double> fused;
    fused.Compute(kind, spec, *layout, weights.data());
    AutoregressiveKernel<double> kernel(kind, spec, *layout, kRows);
    kernel.Forward(weights.data(), fused, inputs);
    double total = kernel.loss().reconstruction;
    for (double r : kernel.loss().complexity) total -= r;
    return total;
  }
};

void CheckAllGradients(ModelKind kind, Form form, double logit_scale = 1) {
  RandomSetup s(kind, form, logit_scale);
  AutoregressiveFused<double> fused;
  fused.Compute(kind, s.spec, *s.layout, s.weights.data());
  AutoregressiveKernel<double> kernel(kind, s.spec, *s.layout, kRows);
  kernel.Forward(s.weights.data(), fused, s.inputs);
  ASSERT_TRUE(kernel.output().allFinite());
  // The loss reported per row adds up to the total.
  double total = kernel.loss().reconstruction;
  for (double r : kernel.loss().complexity) total -= r;
  EXPECT_NEAR(kernel.loss().row_loss.sum(), total, 1e-12 * std::abs(total));
  std::vector<double> wg(s.layout->total(), 0.0);
  std::vector<MatR<double>> ag = s.inputs.a;
  kernel.Backward(s.weights.data(), fused, s.inputs, wg.data(), &ag);
  const MatR<double> gx = kernel.input_grad();
  MatR<double> logit_grad;
  if (s.motor_logits.size() > 0) {
    MotorGradient(s.spec.codec, s.motor_dims, s.motor_logits, s.inputs.given, gx, kRows,
                  &logit_grad);
  }

  // Skipping the weight gradients, as planning does, leaves the other gradients as they are.
  {
    AutoregressiveKernel<double> lean(kind, s.spec, *s.layout, kRows);
    lean.Forward(s.weights.data(), fused, s.inputs);
    std::vector<MatR<double>> ag_lean = s.inputs.a;
    lean.Backward(s.weights.data(), fused, s.inputs, nullptr, &ag_lean);
    for (size_t l = 0; l < ag.size(); ++l) EXPECT_EQ(ag_lean[l], ag[l]) << "layer " << l + 1;
    EXPECT_EQ(lean.input_grad(), gx);
  }

  const double h = 1e-6;
  double worst = 0;
  auto check = [&](double* value, double analytic, const std::string& what) {
    const double old = *value;
    *value = old + h;
    const double plus = s.Loss();
    *value = old - h;
    const double minus = s.Loss();
    *value = old;
    const double numeric = (plus - minus) / (2 * h);
    EXPECT_NEAR(analytic, numeric, 1e-6 + 1e-5 * std::abs(numeric)) << what;
    if (std::abs(numeric) > 1e-3)
      worst = std::max(worst, std::abs(analytic - numeric) / std::abs(numeric));
  };
  for (const TensorSlot& t : s.layout->slots()) {
    for (int i = 0; i < t.size(); ++i) {
      check(&s.weights[t.offset + i], wg[t.offset + i], t.name + "[" + std::to_string(i) + "]");
    }
  }
  if (s.motor_logits.size() > 0) {
    // FM's plan variables: the motor variables u of steps 1..S-1 (step 0 is the given initial
    // frame).
    for (int r = 0; r < s.motor_logits.rows(); ++r) {
      for (int col = kRows; col < s.motor_logits.cols(); ++col) {
        check(&s.motor_logits(r, col), logit_grad(r, col),
              "motor u " + std::to_string(r) + ", " + std::to_string(col));
      }
    }
  } else {
    // dL/dX at every step through the given part, which the closed loop adds to.
    for (Eigen::Index i = 0; i < s.inputs.given.size(); ++i) {
      check(&s.inputs.given.data()[i], gx.data()[i], "input [" + std::to_string(i) + "]");
    }
  }
  for (size_t l = 0; l < s.inputs.a.size(); ++l) {
    for (Eigen::Index i = 0; i < s.inputs.a[l].size(); ++i) {
      check(&s.inputs.a[l].data()[i], ag[l].data()[i],
            "A layer " + std::to_string(l + 1) + " [" + std::to_string(i) + "]");
    }
  }
  const char* form_name = form == Form::kTraining ? "training"
                          : form == Form::kPlan   ? "plan"
                                                  : "online";
  std::printf("%s %s: max relative error %.2e (|gradient| > 1e-3)\n", ModelKindName(kind),
              form_name, worst);
}

TEST(AutoregressiveGradientTest, FmTrainingFormMatchesFiniteDifferences) {
  CheckAllGradients(ModelKind::kFm, Form::kTraining);
}

TEST(AutoregressiveGradientTest, SiTrainingFormMatchesFiniteDifferences) {
  CheckAllGradients(ModelKind::kSi, Form::kTraining);
}

TEST(AutoregressiveGradientTest, FmPlanFormMatchesFiniteDifferences) {
  CheckAllGradients(ModelKind::kFm, Form::kPlan);
}

TEST(AutoregressiveGradientTest, SiPlanFormMatchesFiniteDifferences) {
  CheckAllGradients(ModelKind::kSi, Form::kPlan);
}

TEST(AutoregressiveGradientTest, FmOnlineFormMatchesFiniteDifferences) {
  CheckAllGradients(ModelKind::kFm, Form::kOnline);
}

TEST(AutoregressiveGradientTest, SiOnlineFormMatchesFiniteDifferences) {
  CheckAllGradients(ModelKind::kSi, Form::kOnline);
}

TEST(AutoregressiveGradientTest, LargeLogitsMatchFiniteDifferences) {
  CheckAllGradients(ModelKind::kFm, Form::kTraining, 30);
  CheckAllGradients(ModelKind::kSi, Form::kTraining, 30);
}

}  // namespace
}  // namespace glean::models
