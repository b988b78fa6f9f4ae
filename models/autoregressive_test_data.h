// A small synthetic sensory-motor task for the FM and SI tests: one motor dim (0) drives two
// sensory dims (1 follows the motor value with a lag, 2 integrates it), so that the sensory dims
// at the last frame depend on the motor sequence as an arm's exteroception does.
#ifndef GLEAN_MODELS_AUTOREGRESSIVE_TEST_DATA_H_
#define GLEAN_MODELS_AUTOREGRESSIVE_TEST_DATA_H_

#include <cmath>
#include <vector>

#include "absl/status/statusor.h"
#include "models/autoregressive_trainer.h"
#include "models/eigen_types.h"
#include "models/model.h"
#include "models/network_spec.h"

namespace glean::models {

// 3 dims on [0, 1], 10 bins each, sigma 0.01; T = 12; the goal gives dims 1 and 2. Layers
// 12/8/6 neurons, tau 2/4/8; SI has z_units = neurons and w_I = 0.01.
inline NetworkSpec SmallAutoregressiveSpec(ModelKind kind) {
  const bool si = kind == ModelKind::kSi;
  NetworkSpec spec;
  spec.layers = {{12, si ? 12 : 0, 2.0, 0}, {8, si ? 8 : 0, 4.0, 0}, {6, si ? 6 : 0, 8.0, 0}};
  spec.w_init = si ? 0.01 : 0;
  spec.timesteps = 12;
  spec.codec = Codec({{"motor", "", 0, 1, 0.01, 10},
                      {"follow", "", 0, 1, 0.01, 10},
                      {"travel", "", 0, 1, 0.01, 10}});
  spec.goal_dims = {1, 2};
  return spec;
}

// `count` raw sequences [T, 3]: the motor value rises from 0.2 to a per-sequence level.
inline std::vector<Trajectory> SmallAutoregressiveData(const NetworkSpec& spec, int count) {
  const int T = spec.timesteps;
  std::vector<Trajectory> out;
  for (int n = 0; n < count; ++n) {
    const double level = 0.3 + 0.5 * n / std::max(1, count - 1);
    Trajectory t(T, 3);
    double follow = 0.2, travel = 0.1;
    for (int k = 0; k < T; ++k) {
      const double motor = 0.2 + (level - 0.2) * (1 - std::exp(-0.4 * k));
      t(k, 0) = motor;
      t(k, 1) = follow;
      t(k, 2) = travel;
      follow += 0.5 * (motor - follow);
      travel = std::min(0.95, travel + 0.06 * motor);
    }
    out.push_back(t);
  }
  return out;
}

inline std::vector<MatR<double>> EncodeAll(const NetworkSpec& spec,
                                           const std::vector<Trajectory>& raw) {
  std::vector<MatR<double>> out;
  for (const Trajectory& t : raw) out.push_back(*spec.codec.Encode(t));
  return out;
}

// An FM or SI model trained for 300 epochs on `sequences` of the task (seed 7, rate 0.01, no
// dropout, the paper's closed-loop ratio 0.9).
inline absl::StatusOr<Model> SmallTrainedModel(ModelKind kind, int sequences) {
  Model m;
  m.kind = kind;
  m.spec = SmallAutoregressiveSpec(kind);
  TrainOptions options;
  options.seed = 7;
  options.learning_rate = 0.01;
  options.dropout = 0;
  options.closed_loop_ratio = 0.9;
  const auto targets = EncodeAll(m.spec, SmallAutoregressiveData(m.spec, sequences));
  auto trainer = AutoregressiveTrainer::Create(
      kind, m.spec, options, targets, AutoregressiveInitialState(kind, m.spec, sequences, options));
  if (!trainer.ok()) return trainer.status();
  for (int e = 0; e < 300; ++e) (*trainer)->RunEpoch();
  const TrainingState& s = (*trainer)->state();
  m.weights.assign(s.weights.data(), s.weights.data() + s.weights.size());
  m.a = s.a;
  m.sequences = sequences;
  return m;
}

}  // namespace glean::models

#endif  // GLEAN_MODELS_AUTOREGRESSIVE_TEST_DATA_H_
