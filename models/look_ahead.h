// One-step look-ahead prediction (the paper's Table exp2compare): how well each kind of model
// predicts the next frame of a demonstration when it has seen the demonstration up to now,
// motor states included. It separates a model's sensory prediction from its ability to plan.
//   FM:    the true frames 0..t are its inputs, as in training (the sensory channels blended
//          with its own output by the closed-loop ratio); its output predicts frame t+1.
//   GLean: error regression: A over steps 0..t is inferred (Adam on the ELBO of frames 0..t,
//          weights frozen, warm-started from the window before), then frame t+1 is generated
//          with the posterior means up to t and the prior mean at t+1.
//   SI:    the initial latent is inferred the same way from frames 0..t, with the true frames
//          as its inputs as in training; its output at t+1 is the prediction.
#ifndef GLEAN_MODELS_LOOK_AHEAD_H_
#define GLEAN_MODELS_LOOK_AHEAD_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "models/eigen_types.h"
#include "models/model.h"

namespace glean::models {

struct LookAheadOptions {
  int iterations = 100;  // error-regression iterations per window (GLean, SI)
  double rate = 0.1;     // their Adam rate; epsilon is rate / 10
  uint64_t seed = 0;     // the posterior noise while regressing
  // FM, SI: the share of their own previous output in the sensory inputs, as they were trained
  // (TrainConfig.closed_loop_ratio; the paper's 0.9).
  double closed_loop_ratio = 0.9;
};

// Returns [T, D] raw (expectation decoding): row k >= 1 is the prediction of frame k made from
// frames 0..k-1; row 0, which nothing predicts, is the true first frame. `truth` is [T, D] raw and
// inside the codec's range. Errors name the field and the value.
absl::StatusOr<Trajectory> PredictOneStepAhead(const Model& model, const Trajectory& truth,
                                               const LookAheadOptions& options);

}  // namespace glean::models

#endif  // GLEAN_MODELS_LOOK_AHEAD_H_
