// GLean plan generation: a 2D plan (the shipped intermediate model, 60 candidates x 500
// iterations) and an arm-sized plan (an untrained 30/20/10 network, 17 dims x 10 bins,
// 120 candidates x 1000 iterations), on 1 and 2 threads; the arm plan also with the blocks' 6 dims
// held over frames 1..17.
#include <utility>
#include <vector>

#include "bench/bench_models.h"
#include "benchmark/benchmark.h"
#include "models/io/model_file.h"
#include "models/plan.h"
#include "models/pvrnn_trainer.h"

namespace glean::models {
namespace {

void RunPlan(benchmark::State& st, const Model& model, const VecX<double>& init,
             const VecX<double>& goal, int hold_frames = 0, std::vector<int> hold_dims = {}) {
  PlanOptions options = DefaultPlanOptions(model);
  options.threads = static_cast<int>(st.range(0));
  options.hold_frames = hold_frames;
  options.hold_dims = std::move(hold_dims);
  for (auto _ : st) {
    auto plan = Plan(model, init, goal, options);
    if (!plan.ok()) st.SkipWithError(std::string(plan.status().message()).c_str());
    benchmark::DoNotOptimize(plan->loss);
  }
  st.counters["candidate_iterations_per_s"] =
      benchmark::Counter(static_cast<double>(options.candidates) * options.iterations,
                         benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Plan2D(benchmark::State& st) {
  auto model =
      ReadModelFile(GLEAN_SOURCE_DIR "/model_repository/branching_intermediate/1/model.pb");
  if (!model.ok()) {
    st.SkipWithError("no shipped model");
    return;
  }
  VecX<double> init(2), goal(2);
  init << 0, 0;
  goal << 0.15, 0.85;
  RunPlan(st, *model, init, goal);
}

void BM_PlanArm(benchmark::State& st) {
  Model model;
  model.name = "arm_untrained";
  model.spec = ArmBenchSpec();
  model.sequences = 1;
  TrainOptions options;
  const TrainingState state = InitialState(model.spec, 1, options);
  model.weights.assign(state.weights.data(), state.weights.data() + state.weights.size());
  model.a = state.a;
  model.plan_defaults = {1000, 0.1, 120};
  VecX<double> init = VecX<double>::Constant(17, 40.0), goal = VecX<double>::Constant(9, 55.0);
  RunPlan(st, model, init, goal, static_cast<int>(st.range(1)), {11, 12, 13, 14, 15, 16});
}

BENCHMARK(BM_Plan2D)->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime()->Unit(
    benchmark::kMillisecond);
BENCHMARK(BM_PlanArm)
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({2, 17})
    ->ArgNames({"threads", "hold_frames"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace
}  // namespace glean::models
