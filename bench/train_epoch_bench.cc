// One training epoch (forward, BPTT, Adam) of the paper's networks, on 1 and 2 threads.
//   2D:  60 sequences x 30 steps, 2 dims x 10 bins (the shipped dataset)
//   arm: 120 sequences x 80 steps, 17 dims x 10 bins (smooth synthetic trajectories of the
//        demonstrations' shape; the numbers do not depend on the values)
#include <cmath>

#include "bench/bench_models.h"
#include "benchmark/benchmark.h"
#include "models/dataset.h"
#include "models/pvrnn_trainer.h"
#include "models/reference_specs.h"

namespace glean::models {
namespace {

void RunEpochs(benchmark::State& st, const NetworkSpec& spec,
               const std::vector<MatR<double>>& targets) {
  TrainOptions options;
  options.threads = static_cast<int>(st.range(0));
  options.batch_shards = 2;
  auto trainer =
      *PvrnnTrainer::Create(spec, options, targets, InitialState(spec, targets.size(), options));
  for (int i = 0; i < 20; ++i) trainer->RunEpoch();  // warm up
  for (auto _ : st) benchmark::DoNotOptimize(trainer->RunEpoch().reconstruction);
  // An epoch is counted as three forward passes (forward + backward), the usual convention.
  const double flops = 3 * (RecurrentFlopsPerRowStep(spec) + OutputFlopsPerRowStep(spec)) *
                       spec.timesteps * targets.size();
  st.counters["GFLOPs"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_TrainEpoch2D(benchmark::State& st) {
  const NetworkSpec spec = Branching2dSpec(0.01, 0.005, 0.01);
  const auto data =
      LoadDataset(GLEAN_SOURCE_DIR "/data/branching_path/train/path_2g_60_softmax10.npy",
                  spec.codec, spec.timesteps);
  RunEpochs(st, spec, data->encoded);
}

void BM_TrainEpochArm(benchmark::State& st) {
  const NetworkSpec spec = ArmSpec();
  RunEpochs(st, spec, ArmTargets(spec));
}

// clang-format off
BENCHMARK(BM_TrainEpoch2D)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrainEpochArm)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// clang-format on

}  // namespace
}  // namespace glean::models
