// GLean plan generation: a 2D plan (the shipped intermediate model, 60 candidates x 500
// iterations) and an arm-sized plan (an untrained 30/20/10 network, 17 dims x 10 bins,
// 120 candidates x 1000 iterations), on 1 and 2 threads; the arm plan also with the blocks' 6 dims
// held over frames 1..17. The shipped arm network (arm version 2) on a test scene, the first plan
// a session waits for: cold (its defaults, 120 x 1000) against warm (its warm defaults, 32 x 500,
// from the nearest trained sequences), and the nearest-sequence search alone.
#include <string>
#include <utility>
#include <vector>

#include "bench/bench_models.h"
#include "benchmark/benchmark.h"
#include "models/csv.h"
#include "models/io/model_file.h"
#include "models/plan.h"
#include "models/plan_frames.h"
#include "models/pvrnn_planner.h"
#include "models/pvrnn_trainer.h"
#include "models/warm_start.h"

namespace glean::models {
namespace {

// An iteration counted as two forward passes of every candidate: the forward and the backward to
// A, which needs no weight gradients (a training epoch counts three); the output layer at the
// scored frames only (frame 0, the goal and the held ones).
double PlanFlops(const NetworkSpec& spec, const PlanOptions& options) {
  const int scored = 2 + options.hold_frames;
  return 2.0 * options.candidates * options.iterations *
         (RecurrentFlopsPerRowStep(spec) * spec.timesteps + OutputFlopsPerRowStep(spec) * scored);
}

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
  st.counters["GFLOPs"] = benchmark::Counter(PlanFlops(model.spec, options) * 1e-9,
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
  model.spec = ArmSpec();
  model.sequences = 1;
  TrainOptions options;
  const TrainingState state = InitialState(model.spec, 1, options);
  model.weights.assign(state.weights.data(), state.weights.data() + state.weights.size());
  model.a = state.a;
  model.plan_defaults = {1000, 0.1, 120};
  VecX<double> init = VecX<double>::Constant(17, 40.0), goal = VecX<double>::Constant(9, 55.0);
  RunPlan(st, model, init, goal, static_cast<int>(st.range(1)), {11, 12, 13, 14, 15, 16});
}

// The served arm network and the first test scene of data/arm_refspread: frame 0 and the goal.
struct ArmScene {
  Model model;
  VecX<double> initial, goal;
};

absl::StatusOr<ArmScene> ShippedArmScene() {
  absl::StatusOr<Model> model = ReadModelFile(GLEAN_SOURCE_DIR "/model_repository/arm/2/model.pb");
  if (!model.ok()) return model.status();
  absl::StatusOr<std::vector<Trajectory>> tests =
      ReadSequencesCsv(GLEAN_SOURCE_DIR "/data/arm_refspread/test.csv");
  if (!tests.ok()) return tests.status();
  const Trajectory& t = tests->front();
  ArmScene scene{*std::move(model), t.row(0).transpose(), VecX<double>()};
  scene.goal.resize(scene.model.spec.goal_dims.size());
  for (size_t g = 0; g < scene.model.spec.goal_dims.size(); ++g) {
    scene.goal[g] = t(t.rows() - 1, scene.model.spec.goal_dims[g]);
  }
  return scene;
}

void BM_FirstPlanArm(benchmark::State& st) {
  absl::StatusOr<ArmScene> scene = ShippedArmScene();
  if (!scene.ok()) {
    st.SkipWithError(std::string(scene.status().message()).c_str());
    return;
  }
  PlanOptions options = DefaultPlanOptions(scene->model);
  options.threads = static_cast<int>(st.range(0));
  options.warm_start = st.range(1) != 0;
  if (options.warm_start) {  // the model's warm defaults, what its control sessions start with
    const PlanDefaults& d = scene->model.plan_defaults;
    options.candidates = d.warm_candidates > 0 ? d.warm_candidates : 32;
    options.iterations = d.warm_iterations > 0 ? d.warm_iterations : 500;
  }
  for (auto _ : st) {
    auto plan = Plan(scene->model, scene->initial, scene->goal, options);
    if (!plan.ok()) st.SkipWithError(std::string(plan.status().message()).c_str());
    benchmark::DoNotOptimize(plan->loss);
  }
  st.counters["candidate_iterations_per_s"] =
      benchmark::Counter(static_cast<double>(options.candidates) * options.iterations,
                         benchmark::Counter::kIsIterationInvariantRate);
  st.counters["GFLOPs"] = benchmark::Counter(PlanFlops(scene->model.spec, options) * 1e-9,
                                             benchmark::Counter::kIsIterationInvariantRate);
}

void BM_NearestTrainedArm(benchmark::State& st) {
  absl::StatusOr<ArmScene> scene = ShippedArmScene();
  if (!scene.ok()) {
    st.SkipWithError(std::string(scene.status().message()).c_str());
    return;
  }
  const PlanOptions options = DefaultPlanOptions(scene->model);
  absl::StatusOr<PlanFrames> frames =
      EncodePlanFrames(scene->model.spec, scene->initial, scene->goal, 0, {});
  if (!frames.ok()) {
    st.SkipWithError(std::string(frames.status().message()).c_str());
    return;
  }
  const std::unique_ptr<PlanFamily> family = MakePvrnnFamily(scene->model, *frames, options);
  for (auto _ : st) {
    TrainedNeighbours nearest = NearestTrained(*family, *frames);
    benchmark::DoNotOptimize(nearest.sequences.data());
  }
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
BENCHMARK(BM_FirstPlanArm)
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({2, 0})
    ->Args({2, 1})
    ->ArgNames({"threads", "warm"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK(BM_NearestTrainedArm)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace glean::models
