#include "models/noise.h"

#include <cmath>

namespace glean::models {

template <typename S>
void FillNormals(const CounterRng& rng, int layer, int first_row, int total_rows, int timesteps,
                 MatR<S>* out) {
  const int Z = static_cast<int>(out->rows());
  const int B = static_cast<int>(out->cols()) / timesteps;
  Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> u1(Z, out->cols()),
      u2(Z, out->cols());
  for (int k = 0; k < timesteps; ++k) {
    for (int i = 0; i < B; ++i) {
      const uint64_t row = static_cast<uint64_t>(layer) * total_rows + first_row + i;
      for (int j = 0; j < Z; ++j) {
        const uint64_t index = 2 * ((row * timesteps + k) * Z + j);
        u1(j, k * B + i) = static_cast<float>((rng.Bits(index) >> 40) + 1) * 0x1.0p-24f;  // (0, 1]
        u2(j, k * B + i) = static_cast<float>(rng.Bits(index + 1) >> 40) * 0x1.0p-24f;    // [0, 1)
      }
    }
  }
  *out =
      ((-2.0f * u1.log()).sqrt() * (6.28318530717958647f * u2).cos()).template cast<S>().matrix();
}

double NormalAt(const CounterRng& rng, uint64_t index) {
  const double u1 = rng.Uniform(2 * index), u2 = rng.Uniform(2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

template void FillNormals<float>(const CounterRng&, int, int, int, int, MatR<float>*);
template void FillNormals<double>(const CounterRng&, int, int, int, int, MatR<double>*);

}  // namespace glean::models
