// A same-process baseline: a plain Eigen float GEMM with the shape of the arm network's output
// layer ([170 x 30] x [30 x 4800]), so that the other figures can be read against what this
// machine's GEMM reaches at the moment they were taken; on 2 threads (each its half of the
// columns, the way the kernels split their shards), the yardstick of the 2-thread rows.
#include <memory>

#include "base/thread_pool.h"
#include "benchmark/benchmark.h"
#include "models/eigen_types.h"

namespace glean::models {
namespace {

void BM_EigenGemmBaseline(benchmark::State& st) {
  const int threads = static_cast<int>(st.range(0));
  constexpr int kRows = 170, kDepth = 30, kCols = 4800;
  const MatR<float> a = MatR<float>::Random(kRows, kDepth), b = MatR<float>::Random(kDepth, kCols);
  MatR<float> c(kRows, kCols);
  ThreadPool pool(threads);
  const int part = kCols / threads;
  for (auto _ : st) {
    pool.ParallelFor(threads, [&](int t) {
      c.middleCols(t * part, part).noalias() = a * b.middleCols(t * part, part);
    });
    benchmark::DoNotOptimize(c.data());
  }
  st.counters["GFLOPs"] = benchmark::Counter(2.0 * kRows * kDepth * kCols * 1e-9,
                                             benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_EigenGemmBaseline)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace glean::models
