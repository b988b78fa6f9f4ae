// The architectures of the paper's networks (Tables exp1rnn and exp2rnn), for tests and tools.
#ifndef GLEAN_MODELS_REFERENCE_SPECS_H_
#define GLEAN_MODELS_REFERENCE_SPECS_H_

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

}  // namespace glean::models

#endif  // GLEAN_MODELS_REFERENCE_SPECS_H_
