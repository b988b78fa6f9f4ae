// The architectures of the paper's networks (Tables exp1rnn and exp2rnn), for tests and tools.
#ifndef GLEAN_MODELS_REFERENCE_SPECS_H_
#define GLEAN_MODELS_REFERENCE_SPECS_H_

#include <string>
#include <vector>

#include "models/network_spec.h"

namespace glean::models {

// The 2D branching-path network: layers 20/10 neurons, 2/1 z-units, tau 4/8; x and y on [0, 1]
// with sigma 0.005 and 10 bins; T = 30.
inline NetworkSpec Branching2dSpec(double w1, double w2, double w_init) {
  NetworkSpec spec;
  spec.layers = {{20, 2, 4.0, w1}, {10, 1, 8.0, w2}};
  spec.w_init = w_init;
  spec.timesteps = 30;
  spec.codec = Codec({{"x", "", 0, 1, 0.005, 10}, {"y", "", 0, 1, 0.005, 10}});
  return spec;
}

// The arm network: 30/20/10 neurons, 3/2/1 z-units, tau 2/4/8, 17 dims x 10 bins on [-30, 120]
// with sigma 220, T = 80; the goal gives dims 8-16 (the gripper's and the blocks' positions).
inline NetworkSpec ArmSpec() {
  NetworkSpec spec;
  spec.layers = {{30, 3, 2.0, 0.0008}, {20, 2, 4.0, 0.0004}, {10, 1, 8.0, 0.0002}};
  spec.w_init = 0.001;
  spec.timesteps = 80;
  std::vector<DimCodec> dims;
  dims.reserve(17);
  for (int j = 0; j < 17; ++j) dims.push_back({"d" + std::to_string(j), "", -30, 120, 220, 10});
  spec.codec = Codec(dims);
  for (int j = 8; j < 17; ++j) spec.goal_dims.push_back(j);
  return spec;
}

}  // namespace glean::models

#endif  // GLEAN_MODELS_REFERENCE_SPECS_H_
