// A same-process baseline: a plain Eigen float GEMM with the shape of the arm network's output
// layer ([170 x 30] x [30 x 4800]), so that the other figures can be read against what this
// machine's GEMM reaches at the moment they were taken.
#include "benchmark/benchmark.h"
#include "models/eigen_types.h"

namespace glean::models {
namespace {

void BM_EigenGemmBaseline(benchmark::State& st) {
  const MatR<float> a = MatR<float>::Random(170, 30), b = MatR<float>::Random(30, 4800);
  MatR<float> c(170, 4800);
  for (auto _ : st) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
  }
  st.counters["GFLOPs"] = benchmark::Counter(2.0 * 170 * 30 * 4800 * 1e-9,
                                             benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_EigenGemmBaseline)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace glean::models
