// What the benchmarks share beside the reference networks (models/reference_specs.h): the arm's
// synthetic training targets and the flop counts of a pass.
#ifndef GLEAN_BENCH_BENCH_MODELS_H_
#define GLEAN_BENCH_BENCH_MODELS_H_

#include <cmath>
#include <vector>

#include "models/eigen_types.h"
#include "models/network_spec.h"
#include "models/reference_specs.h"

namespace glean::models {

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
