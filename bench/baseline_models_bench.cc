// The baseline models of the arm experiment, FM and SI, at the arm's sizes: one training epoch
// (120 sequences x 80 steps, 17 dims x 10 bins, on 1 and 2 threads; compare BM_TrainEpochArm,
// GLean's) and plan iterations (120 candidates, the arm plan's default).
#include <cmath>

#include "bench/bench_models.h"
#include "benchmark/benchmark.h"
#include "models/autoregressive_trainer.h"
#include "models/plan.h"

namespace glean::models {
namespace {

NetworkSpec ArmSpecOf(ModelKind kind) {
  NetworkSpec spec = ArmSpec();
  for (LayerSpec& l : spec.layers) {
    l.z_units = kind == ModelKind::kSi ? l.neurons : 0;
    l.w = 0;
  }
  spec.w_init = kind == ModelKind::kSi ? 0.001 : 0;
  return spec;
}

// Smooth synthetic trajectories of the demonstrations' shape; the timings do not depend on the
// values.
void TrainEpochs(benchmark::State& st, ModelKind kind) {
  const NetworkSpec spec = ArmSpecOf(kind);
  const auto targets = ArmTargets(spec);
  TrainOptions options;
  options.threads = static_cast<int>(st.range(0));
  options.gradient_clip_norm = kind == ModelKind::kSi ? 50 : 0;
  auto trainer = *AutoregressiveTrainer::Create(
      kind, spec, options, targets,
      AutoregressiveInitialState(kind, spec, static_cast<int>(targets.size()), options));
  for (int i = 0; i < 5; ++i) trainer->RunEpoch();  // warm up
  for (auto _ : st) benchmark::DoNotOptimize(trainer->RunEpoch().reconstruction);
}

void BM_TrainEpochArmFm(benchmark::State& st) { TrainEpochs(st, ModelKind::kFm); }
void BM_TrainEpochArmSi(benchmark::State& st) { TrainEpochs(st, ModelKind::kSi); }

// 20 iterations of a 120-candidate plan with a briefly trained model, per benchmark iteration.
void PlanIterations(benchmark::State& st, ModelKind kind) {
  const NetworkSpec spec = ArmSpecOf(kind);
  const auto targets = ArmTargets(spec);
  TrainOptions options;
  auto trainer = *AutoregressiveTrainer::Create(
      kind, spec, options, targets,
      AutoregressiveInitialState(kind, spec, static_cast<int>(targets.size()), options));
  for (int i = 0; i < 5; ++i) trainer->RunEpoch();
  Model model;
  model.kind = kind;
  model.spec = spec;
  const TrainingState& s = trainer->state();
  model.weights.assign(s.weights.data(), s.weights.data() + s.weights.size());
  model.a = s.a;
  model.sequences = static_cast<int>(targets.size());
  const Trajectory raw = spec.codec.DecodeExact(targets[3]);
  const VecX<double> initial = raw.row(0).transpose();
  const VecX<double> goal = raw.row(spec.timesteps - 1).tail(9).transpose();
  PlanOptions o;
  o.iterations = 20;
  o.rate = 0.1;
  o.candidates = 120;
  o.threads = static_cast<int>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(Plan(model, initial, goal, o)->loss);
}

void BM_Plan20IterationsArmFm(benchmark::State& st) { PlanIterations(st, ModelKind::kFm); }
void BM_Plan20IterationsArmSi(benchmark::State& st) { PlanIterations(st, ModelKind::kSi); }

// clang-format off
BENCHMARK(BM_TrainEpochArmFm)->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrainEpochArmSi)->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Plan20IterationsArmFm)->Arg(2)->ArgName("threads")->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Plan20IterationsArmSi)->Arg(2)->ArgName("threads")->UseRealTime()
    ->Unit(benchmark::kMillisecond);
// clang-format on

}  // namespace
}  // namespace glean::models
