// The percentile the load benches report.
#ifndef GLEAN_BENCH_PERCENTILE_H_
#define GLEAN_BENCH_PERCENTILE_H_

#include <algorithm>
#include <cstddef>
#include <vector>

namespace glean::bench {

// The value at rank p (0..1) of `v`, the nearest rank; 0 for none.
inline double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

}  // namespace glean::bench

#endif  // GLEAN_BENCH_PERCENTILE_H_
