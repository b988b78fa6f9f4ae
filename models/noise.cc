#include "models/noise.h"

#include <cmath>

namespace glean::models {

template <typename S>
void FillNormals(const CounterRng& rng, int layer, int first_row, int total_rows, int timesteps,
                 MatR<S>* out) {
  const int Z = static_cast<int>(out->cols());
  const int B = static_cast<int>(out->rows()) / timesteps;
  Eigen::ArrayXf u1(out->size()), u2(out->size());
  Eigen::Index e = 0;
  for (int k = 0; k < timesteps; ++k) {
    for (int i = 0; i < B; ++i) {
      const uint64_t row = static_cast<uint64_t>(layer) * total_rows + first_row + i;
      for (int j = 0; j < Z; ++j, ++e) {
        const uint64_t index = 2 * ((row * timesteps + k) * Z + j);
        u1[e] = static_cast<float>((rng.Bits(index) >> 40) + 1) * 0x1.0p-24f;  // (0, 1]
        u2[e] = static_cast<float>(rng.Bits(index + 1) >> 40) * 0x1.0p-24f;    // [0, 1)
      }
    }
  }
  const Eigen::ArrayXf normal = (-2.0f * u1.log()).sqrt() * (6.28318530717958647f * u2).cos();
  for (Eigen::Index i = 0; i < out->size(); ++i) out->data()[i] = static_cast<S>(normal[i]);
}

double NormalAt(const CounterRng& rng, uint64_t index) {
  const double u1 = rng.Uniform(2 * index), u2 = rng.Uniform(2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

template void FillNormals<float>(const CounterRng&, int, int, int, int, MatR<float>*);
template void FillNormals<double>(const CounterRng&, int, int, int, int, MatR<double>*);

}  // namespace glean::models
