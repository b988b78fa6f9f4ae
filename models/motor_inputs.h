// FM's plan variables: one u per motor dim and step, the raw value x = min + (max - min)
// sigmoid(u), encoded by the model's codec, so that every motor input is a valid encoded value
// inside the codec range (autoregressive_planner.h).
#ifndef GLEAN_MODELS_MOTOR_INPUTS_H_
#define GLEAN_MODELS_MOTOR_INPUTS_H_

#include <cmath>
#include <vector>

#include "models/codec.h"
#include "models/eigen_types.h"

namespace glean::models {

// x = min + (max - min) sigmoid(u) of one dim.
template <typename S>
S MotorValue(const DimCodec& d, S u) {
  return static_cast<S>(d.min) + static_cast<S>(d.max - d.min) / (S(1) + std::exp(-u));
}

// For steps s >= 1 (columns s*rows + i), writes the codec's encoding of x = MotorValue(u) of each
// motor dim into that dim's channels of `given` ([C, S*rows]). `u` is [motor dims, S*rows]; the
// columns of step 0 are not read.
template <typename S>
void SetMotorInputs(const Codec& codec, const std::vector<int>& motor_dims, const MatR<S>& u,
                    int rows, MatR<S>* given);

// The gradient on u from dL/dX (`input_grad`, [C, S*rows]) and the inputs `given` that
// SetMotorInputs wrote; 0 at step 0.
template <typename S>
void MotorGradient(const Codec& codec, const std::vector<int>& motor_dims, const MatR<S>& u,
                   const MatR<S>& given, const MatR<S>& input_grad, int rows, MatR<S>* grad);

}  // namespace glean::models

#endif  // GLEAN_MODELS_MOTOR_INPUTS_H_
