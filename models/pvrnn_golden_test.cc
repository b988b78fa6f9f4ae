// Reproduces the golden numbers of docs/numerics.md sec. 9: deterministic weights,
// A and noise on the 2D architecture with training sequences 0-2.
#include <cmath>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "models/dataset.h"
#include "models/generator.h"
#include "models/pvrnn_kernel.h"
#include "models/reference_specs.h"

namespace glean::models {
namespace {

constexpr int kSeqs = 3;

template <typename S>
struct GoldenSetup {
  NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  ParamLayout layout{spec};
  std::vector<S> weights;
  ShardInputs<S> inputs;
  std::vector<MatR<double>> data;  // float32-rounded targets [T, C] per sequence

  GoldenSetup() {
    const int T = spec.timesteps, L = spec.num_layers(), C = spec.codec.channels();
    weights.resize(layout.total());
    for (size_t p = 0; p < layout.slots().size(); ++p) {
      const TensorSlot& t = layout.slots()[p];
      const bool kernel = t.name[0] == 'W';
      for (int k = 0; k < t.size(); ++k) {
        weights[t.offset + k] = static_cast<S>(kernel ? 0.5 * std::sin(0.7 * k + (p + 1))
                                                      : 0.1 * std::cos(0.3 * k + (p + 1)));
      }
    }
    auto dataset = LoadDataset(
        GLEAN_SOURCE_DIR "/data/branching_path/train/path_2g_60_softmax10.npy", spec.codec, T);
    EXPECT_TRUE(dataset.ok()) << dataset.status();
    for (int n = 0; n < kSeqs; ++n) {
      data.push_back(dataset->encoded[n].template cast<float>().template cast<double>());
    }
    inputs.rows = kSeqs;
    const int max_z = spec.max_z();
    for (int l = 0; l < L; ++l) {
      const int Z = spec.layers[l].z_units;
      MatR<S> a(2 * Z, T * kSeqs), eps(Z, T * kSeqs);
      for (int t = 0; t < T; ++t) {
        for (int n = 0; n < kSeqs; ++n) {
          for (int c = 0; c < 2 * Z; ++c) {
            const int flat = ((t * (L + 1) + (l + 1)) * kSeqs + n) * (2 * max_z) + c;
            a(c, t * kSeqs + n) = static_cast<S>(0.3 * std::sin(0.13 * flat + 0.5));
          }
          for (int j = 0; j < Z; ++j) {
            eps(j, t * kSeqs + n) =
                static_cast<S>(std::sin(0.37 * t + 1.1 * n + 2.3 * (l + 1) + 0.7 * j + 0.2));
          }
        }
      }
      inputs.a.push_back(a);
      inputs.eps.push_back(eps);
    }
    SetTargets(data, [](int, int) { return true; });
    SetWeights([&](int, int) { return 1.0 / C; });
  }

  // Targets per (step, row); `keep(k, n)` false zeroes the frame.
  template <typename F>
  void SetTargets(const std::vector<MatR<double>>& seqs, F keep) {
    const int T = spec.timesteps, C = spec.codec.channels();
    inputs.weighted_target.setZero(C, T * kSeqs);
    inputs.log_target.setZero(C, T * kSeqs);
    for (int k = 0; k < T; ++k) {
      for (int n = 0; n < kSeqs; ++n) {
        if (!keep(k, n)) continue;
        for (int c = 0; c < C; ++c) {
          const double v = seqs[n](k, c);
          inputs.weighted_target(c, k * kSeqs + n) = static_cast<S>(v);
          inputs.log_target(c, k * kSeqs + n) =
              v > 0 ? static_cast<S>(std::log(static_cast<S>(v))) : S(0);
        }
      }
    }
  }

  template <typename F>
  void SetWeights(F weight) {
    const int T = spec.timesteps;
    inputs.frame_weight.resize(T * kSeqs);
    inputs.scored_steps.clear();
    for (int k = 0; k < T; ++k) {
      bool any = false;
      for (int n = 0; n < kSeqs; ++n) {
        inputs.frame_weight[k * kSeqs + n] = static_cast<S>(weight(k, n));
        any = any || weight(k, n) != 0;
      }
      if (any) inputs.scored_steps.push_back(k);
    }
  }

  double Total(const PvrnnKernel<S>& kernel) const {
    double total = kernel.loss().reconstruction;
    for (double r : kernel.loss().complexity) total -= r;
    return total;
  }
};

template <typename S>
class GoldenTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(GoldenTest, Scalars);

// float32 agrees to about 1e-5 relative; float64 to the 9 digits printed.
template <typename S>
double Tolerance() {
  return std::is_same_v<S, float> ? 2e-5 : 2e-8;
}

template <typename S>
void ExpectRel(double actual, double expected, double rel, const std::string& what) {
  EXPECT_NEAR(actual, expected, rel * std::max(1e-3, std::abs(expected))) << what;
}

TYPED_TEST(GoldenTest, ForwardValues) {
  using S = TypeParam;
  GoldenSetup<S> g;
  FusedWeights<S> fused;
  fused.Compute(g.spec, g.layout, g.weights.data());
  PvrnnKernel<S> kernel(g.spec, g.layout, kSeqs);
  kernel.Forward(g.weights.data(), fused, g.inputs);
  const double tol = Tolerance<S>();
  const double d1[] = {0.0892575094, 0.0448145664, -0.0250011253, -0.0893223248, -0.119660696};
  for (int i = 0; i < 5; ++i) ExpectRel<S>(kernel.d()(0, i), d1[i], tol, "d1[t=0][seq0]");
  const double x0[] = {0.0916092517, 0.0958353473, 0.101956896,  0.107915753,  0.111115709,
                       0.109882509,  0.104654465,  0.0976730148, 0.0915111844, 0.0878458698};
  for (int i = 0; i < 10; ++i) ExpectRel<S>(kernel.output()(0, i), x0[i], tol, "x[seq0][t=0]");
  const double x29[] = {0.0960840118, 0.102856445, 0.10999032,   0.112899685,  0.109254157,
                        0.100970456,  0.092563748, 0.0880538171, 0.0896213257, 0.0977060339};
  for (int i = 0; i < 10; ++i) {
    ExpectRel<S>(kernel.output()(29 * kSeqs + 2, 10 + i), x29[i], tol, "x[seq2][t=29]");
  }
  // The golden file prints -2 KL / Z per layer.
  const double kl1[] = {-0.196290412, -0.103866934, -0.177262164};
  for (int t = 0; t < 3; ++t)
    ExpectRel<S>(-2 * kernel.kl()(t * kSeqs, 0) / 2, kl1[t], tol, "KL l1");
  ExpectRel<S>(-2 * kernel.kl()(29 * kSeqs + 1, 1), -0.241908845, tol, "KL l2");
}

TYPED_TEST(GoldenTest, TestForm) {
  using S = TypeParam;
  GoldenSetup<S> g;
  FusedWeights<S> fused;
  fused.Compute(g.spec, g.layout, g.weights.data());
  PvrnnKernel<S> kernel(g.spec, g.layout, kSeqs);
  kernel.Forward(g.weights.data(), fused, g.inputs);
  const double tol = Tolerance<S>();
  ExpectRel<S>(kernel.loss().reconstruction, 15.1707367, tol, "rec");
  ExpectRel<S>(kernel.loss().complexity[0], -0.12585704, tol, "reg l1");
  ExpectRel<S>(kernel.loss().complexity[1], -0.271021118, tol, "reg l2");
  ExpectRel<S>(g.Total(kernel), 15.5676148, tol, "total");
  EXPECT_NEAR(kernel.loss().row_loss.sum(), g.Total(kernel), 1e-4);
}

TYPED_TEST(GoldenTest, TrainForm) {
  using S = TypeParam;
  GoldenSetup<S> g;
  const int C = g.spec.codec.channels();
  g.SetWeights([&](int k, int n) { return (n + k + 1) % 2 * 2.0 / C; });
  FusedWeights<S> fused;
  fused.Compute(g.spec, g.layout, g.weights.data());
  PvrnnKernel<S> kernel(g.spec, g.layout, kSeqs);
  kernel.Forward(g.weights.data(), fused, g.inputs);
  ExpectRel<S>(kernel.loss().reconstruction, 15.2015527, Tolerance<S>(), "rec");
  ExpectRel<S>(g.Total(kernel), 15.5984309, Tolerance<S>(), "total");
}

TYPED_TEST(GoldenTest, PlanForm) {
  using S = TypeParam;
  GoldenSetup<S> g;
  const int T = g.spec.timesteps, C = g.spec.codec.channels();
  std::vector<MatR<double>> plan_targets(kSeqs, g.data[0]);
  g.SetTargets(plan_targets, [&](int k, int) { return k == 0 || k == T - 1; });
  g.SetWeights([&](int k, int) { return (k == 0 || k == T - 1) ? (T / 3.0) / C : 0.0; });
  ASSERT_EQ(g.inputs.scored_steps, (std::vector<int>{0, T - 1}));
  FusedWeights<S> fused;
  fused.Compute(g.spec, g.layout, g.weights.data());
  PvrnnKernel<S> kernel(g.spec, g.layout, kSeqs);
  kernel.Forward(g.weights.data(), fused, g.inputs);
  ExpectRel<S>(kernel.loss().reconstruction, 10.99867, Tolerance<S>(), "rec");
  ExpectRel<S>(g.Total(kernel), 11.3955481, Tolerance<S>(), "total");
}

TYPED_TEST(GoldenTest, Gradients) {
  using S = TypeParam;
  GoldenSetup<S> g;
  FusedWeights<S> fused;
  fused.Compute(g.spec, g.layout, g.weights.data());
  PvrnnKernel<S> kernel(g.spec, g.layout, kSeqs);
  kernel.Forward(g.weights.data(), fused, g.inputs);
  std::vector<S> wg(g.layout.total(), S(0));
  std::vector<MatR<S>> ag = g.inputs.a;
  kernel.Backward(g.weights.data(), fused, g.inputs, wg.data(), &ag);
  // The golden gradients are central differences with h = 1e-6 in float64, good to ~1e-7.
  const double tol = std::is_same_v<S, float> ? 1e-4 : 1e-6;
  ExpectRel<S>(ag[0](0, 0 * kSeqs + 0), 0.01155372, tol, "dA[0,1,0,0]");
  ExpectRel<S>(ag[0](2, 5 * kSeqs + 1), -0.009171472, tol, "dA[5,1,1,2]");
  ExpectRel<S>(ag[1](1, 29 * kSeqs + 2), 0.007153388, tol, "dA[29,2,2,1]");
  const TensorSlot& wout = g.layout.slots()[g.layout.Wout()];
  ExpectRel<S>(wg[wout.offset + 3 * wout.cols + 7], -0.0293519, tol, "dWout[3,7]");
  const TensorSlot& bh1 = g.layout.slots()[g.layout.layer(0).bh];
  ExpectRel<S>(wg[bh1.offset + 4], 0.8459498, tol, "dbh1[4]");
}

// Prior mode: z from the prior at every step, eps_p = the golden noise with offset 1.2.
TEST(GoldenGeneratorTest, PriorMode) {
  GoldenSetup<float> g;
  const int T = g.spec.timesteps;
  std::vector<MatR<double>> a, eps_q, eps_p;
  for (int l = 0; l < g.spec.num_layers(); ++l) {
    a.push_back(g.inputs.a[l].transpose().cast<double>());
    eps_q.push_back(g.inputs.eps[l].transpose().cast<double>());
    MatR<double> e(T * kSeqs, g.spec.layers[l].z_units);
    for (int t = 0; t < T; ++t) {
      for (int n = 0; n < kSeqs; ++n) {
        for (int j = 0; j < e.cols(); ++j) {
          e(t * kSeqs + n, j) = std::sin(0.37 * t + 1.1 * n + 2.3 * (l + 1) + 0.7 * j + 1.2);
        }
      }
    }
    eps_p.push_back(e);
  }
  const Generation gen = GenerateWithNoise(g.spec, g.weights, a, eps_q, eps_p, 0);
  const double expected[] = {0.0838054174, 0.0925197045, 0.105647326,  0.118076473,  0.12310542,
                             0.117513949,  0.104719789,  0.0914521834, 0.0827274849, 0.0804322533};
  for (int i = 0; i < 10; ++i)
    ExpectRel<float>(gen.outputs[0](29, i), expected[i], 2e-5, "prior x");

  // With z from the posterior everywhere, the step-by-step generator and the batched kernel
  // compute the same network.
  const Generation post = GenerateWithNoise(g.spec, g.weights, a, eps_q, eps_p, T);
  FusedWeights<double> fused;
  std::vector<double> wd(g.weights.begin(), g.weights.end());
  fused.Compute(g.spec, g.layout, wd.data());
  GoldenSetup<double> gd;
  PvrnnKernel<double> kernel(gd.spec, gd.layout, kSeqs);
  kernel.Forward(wd.data(), fused, gd.inputs);
  for (int n = 0; n < kSeqs; ++n) {
    for (int k = 0; k < T; ++k) {
      for (int c = 0; c < g.spec.codec.channels(); ++c) {
        ASSERT_NEAR(post.outputs[n](k, c), kernel.output()(k * kSeqs + n, c), 1e-6);
      }
      ASSERT_NEAR(post.kl(k * kSeqs + n, 0), kernel.kl()(k * kSeqs + n, 0), 1e-6);
    }
  }
}

}  // namespace
}  // namespace glean::models
