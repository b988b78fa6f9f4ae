// Network shapes the benchmarks share.
#ifndef GLEAN_BENCH_BENCH_MODELS_H_
#define GLEAN_BENCH_BENCH_MODELS_H_

#include <cmath>
#include <string>
#include <vector>

#include "models/eigen_types.h"
#include "models/network_spec.h"

namespace glean::models {

// The paper's arm network (Table exp2rnn): 30/20/10 neurons, 3/2/1 z-units, tau 2/4/8, 17 dims x
// 10 bins on [-30, 120], T = 80; the goal gives dims 8-16.
inline NetworkSpec ArmBenchSpec() {
  NetworkSpec spec;
  spec.layers = {{30, 3, 2.0, 0.0008}, {20, 2, 4.0, 0.0004}, {10, 1, 8.0, 0.0002}};
  spec.w_init = 0.001;
  spec.timesteps = 80;
  std::vector<DimCodec> dims;
  for (int j = 0; j < 17; ++j) dims.push_back({"d" + std::to_string(j), "", -30, 120, 220, 10});
  spec.codec = Codec(dims);
  for (int j = 8; j < 17; ++j) spec.goal_dims.push_back(j);
  return spec;
}

// Flops (2 per multiply-add) of one forward pass per (row, step), counted on the unfused network:
// the layers' recurrence, z and prior, and apart the output layer, which a plan runs only at the
// frames it scores.
inline double RecurrentFlopsPerRowStep(const NetworkSpec& spec) {
  double f = 0;
  for (int l = 0; l < spec.num_layers(); ++l) {
    const double n = spec.layers[l].neurons, z = spec.layers[l].z_units;
    const double up = l + 1 < spec.num_layers() ? spec.layers[l + 1].neurons : 0;
    f += 2 * z * n + 2 * n * n + 2 * up * n + 2 * n * n + 4 * n * z;
  }
  return f;
}
inline double OutputFlopsPerRowStep(const NetworkSpec& spec) {
  return 2.0 * spec.layers[0].neurons * spec.codec.channels();
}

// 120 encoded training sequences for an arm-shaped spec: smooth synthetic trajectories of the
// demonstrations' shape (an epoch's cost does not depend on the values).
inline std::vector<MatR<double>> ArmTargets(const NetworkSpec& spec) {
  std::vector<MatR<double>> out;
  for (int n = 0; n < 120; ++n) {
    Trajectory raw(spec.timesteps, 17);
    for (int k = 0; k < spec.timesteps; ++k) {
      for (int j = 0; j < 17; ++j)
        raw(k, j) = 45 + 40 * std::sin(0.05 * k * (1 + j % 5) + 0.3 * n + j);
    }
    out.push_back(*spec.codec.Encode(raw));
  }
  return out;
}

}  // namespace glean::models

#endif  // GLEAN_BENCH_BENCH_MODELS_H_
