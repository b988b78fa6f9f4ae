// Generation with a trained PV-RNN (docs/numerics.md sec. 6): posterior regeneration, prior
// generation and target regeneration. Forward only, step by step, since with z from the prior
// every z depends on the previous d.
#ifndef GLEAN_MODELS_GENERATOR_H_
#define GLEAN_MODELS_GENERATOR_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "models/eigen_types.h"
#include "models/network_spec.h"

namespace glean::models {

enum class GenerationMode {
  kPosterior,  // every row n uses trained sequence n's A at every step
  kPrior,      // z from the prior at every step: N(0, I) at k = 0, then the learned prior
  kTarget,     // A at k = 0 from one trained sequence for every row, the prior after
};

struct Generation {
  std::vector<Trajectory> trajectories;  // per row, decoded by the expectation (as the reference)
  std::vector<MatR<double>> outputs;     // per row, the softmax outputs [T, C]
  MatR<double> kl;                       // [T * rows, L]: KL(q||p) summed over units, row k*rows+n
};

// The step-by-step forward pass. `a` per layer [T*B, 2Z] (sigma pre-activations, then mu);
// eps_q and eps_p per layer [T*B, Z]; z comes from the posterior at steps k < posterior_steps and
// from the prior after.
Generation GenerateWithNoise(const NetworkSpec& spec, const std::vector<float>& weights,
                             const std::vector<MatR<double>>& a,
                             const std::vector<MatR<double>>& eps_q,
                             const std::vector<MatR<double>>& eps_p, int posterior_steps);

struct GenerationRequest {
  GenerationMode mode = GenerationMode::kPrior;
  int samples = 60;         // rows for kPrior and kTarget; kPosterior uses every trained sequence
  int target_sequence = 0;  // kTarget: whose A_1 every sample starts from
  uint64_t seed = 0;
};

// `trained_a`: per layer [T * sequences, 2Z], row k * sequences + n (the model file's A).
absl::StatusOr<Generation> Generate(const NetworkSpec& spec, const std::vector<float>& weights,
                                    const std::vector<MatR<float>>& trained_a, int sequences,
                                    const GenerationRequest& request);

}  // namespace glean::models

#endif  // GLEAN_MODELS_GENERATOR_H_
