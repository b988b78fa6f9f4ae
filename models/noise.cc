#include "models/noise.h"

#include <cmath>

namespace glean::models {

template <typename S>
void FillNormals(const CounterRng& rng, int layer, int first_row, int total_rows, int timesteps,
                 MatR<S>* out) {
  const int Z = static_cast<int>(out->rows()), TB = static_cast<int>(out->cols());
  const int B = TB / timesteps, P = (Z + 1) / 2;  // Box-Muller gives units 2q and 2q+1 from pair q
  using ArrayR = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  ArrayR u1(P, TB), u2(P, TB);
  for (int q = 0; q < P; ++q) {
    for (int k = 0; k < timesteps; ++k) {
      float* v1 = &u1(q, k * B);
      float* v2 = &u2(q, k * B);
      // Contiguous in i, with an index linear in i, so that the hashing vectorises.
      for (int i = 0; i < B; ++i) {
        const uint64_t row = static_cast<uint64_t>(layer) * total_rows + first_row + i;
        const uint64_t index = 2 * ((row * timesteps + k) * P + q);
        v1[i] = static_cast<float>((rng.Bits(index) >> 40) + 1) * 0x1.0p-24f;  // (0, 1]
        v2[i] = static_cast<float>(rng.Bits(index + 1) >> 40) * 0x1.0p-24f;    // [0, 1)
      }
    }
  }
  const ArrayR radius = (-2.0f * u1.log()).sqrt();
  const ArrayR angle = 6.28318530717958647f * u2;
  for (int q = 0; q < P; ++q) {
    out->row(2 * q) = (radius.row(q) * angle.row(q).cos()).template cast<S>().matrix();
    if (2 * q + 1 < Z)
      out->row(2 * q + 1) = (radius.row(q) * angle.row(q).sin()).template cast<S>().matrix();
  }
}

double NormalAt(const CounterRng& rng, uint64_t index) {
  const double u1 = rng.Uniform(2 * index), u2 = rng.Uniform(2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

template void FillNormals<float>(const CounterRng&, int, int, int, int, MatR<float>*);
template void FillNormals<double>(const CounterRng&, int, int, int, int, MatR<double>*);

}  // namespace glean::models
