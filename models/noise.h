// The random draws of training and generation, as pure functions of (seed, purpose, epoch, row),
// so that results do not depend on the thread count and a resumed run continues the same draws.
#ifndef GLEAN_MODELS_NOISE_H_
#define GLEAN_MODELS_NOISE_H_

#include <cstdint>

#include "base/counter_rng.h"
#include "models/eigen_types.h"

namespace glean::models {

enum class NoisePurpose : uint64_t {
  kPosterior = 1,  // epsilon of z^q
  kPrior = 2,      // epsilon of z^p
  kDropout = 3,    // error-signal dropout masks
  kInit = 4,       // weight initialisation
  kPlanInit = 5,   // FM plans: the initial motor sequences of the candidates
};

// The generator of one purpose in one epoch (or one generation run).
inline CounterRng NoiseStream(uint64_t seed, NoisePurpose purpose, uint64_t epoch) {
  return CounterRng(seed, static_cast<uint64_t>(purpose)).Substream(epoch);
}

// Fills `out` ([Z, T*B], column k*B + i for batch row i at step k) with standard normals. Batch
// row i is global row
// `first_row + i` of `total_rows`, so a shard draws exactly what the whole batch would.
// Box-Muller from two counter uniforms per value; float precision is ample for noise.
template <typename S>
void FillNormals(const CounterRng& rng, int layer, int first_row, int total_rows, int timesteps,
                 MatR<S>* out);

// A standard normal (Box-Muller, double precision) for one index.
double NormalAt(const CounterRng& rng, uint64_t index);

}  // namespace glean::models

#endif  // GLEAN_MODELS_NOISE_H_
