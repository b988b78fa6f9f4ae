// One control step of online planning (models/online_planner.h) on the shipped arm network
// arm_refspread_intermediate, on one thread, as a robot's controller runs it every frame:
// observe the next frame of a demonstration (data/arm_refspread test 0) and replan. Per step
// median and p99 (ms) come as counters beside the mean; the untimed first plan is short.
#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "models/csv.h"
#include "models/io/model_file.h"
#include "models/online_planner.h"

namespace glean::models {
namespace {

void BM_ControlStepArm(benchmark::State& st) {
  auto model =
      ReadModelFile(GLEAN_SOURCE_DIR "/model_repository/arm_refspread_intermediate/1/model.pb");
  auto sequences = ReadSequencesCsv(GLEAN_SOURCE_DIR "/data/arm_refspread/test.csv");
  if (!model.ok() || !sequences.ok()) {
    st.SkipWithError("no shipped arm model or test data");
    return;
  }
  const Trajectory& truth = (*sequences)[0];
  const int T = model->spec.timesteps;
  VecX<double> goal(model->spec.goal_dims.size());
  for (size_t g = 0; g < model->spec.goal_dims.size(); ++g)
    goal[g] = truth(T - 1, model->spec.goal_dims[g]);
  OnlinePlanOptions options;
  options.first = DefaultPlanOptions(*model);
  options.first.iterations = 50;
  options.first.threads = 1;
  options.step_iterations = static_cast<int>(st.range(0));
  options.step_candidates = static_cast<int>(st.range(1));
  options.window = static_cast<int>(st.range(2));
  auto start = [&] {
    auto p = OnlinePlanner::Start(*model, truth.row(0).transpose(), goal, options, PlanLimits());
    return p.ok() ? *std::move(p) : nullptr;
  };
  std::unique_ptr<OnlinePlanner> planner = start();
  std::vector<double> ms;
  for (auto _ : st) {
    if (planner == nullptr || planner->last().frame == T - 2) {
      st.PauseTiming();
      planner = start();
      st.ResumeTiming();
      if (planner == nullptr) {
        st.SkipWithError("the first plan failed");
        break;
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    auto step = planner->Observe(truth.row(planner->last().frame + 1).transpose());
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (!step.ok()) st.SkipWithError(std::string(step.status().message()).c_str());
    benchmark::DoNotOptimize(step->result.loss);
  }
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  st.counters["p50_ms"] = ms[ms.size() / 2];
  st.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
}

BENCHMARK(BM_ControlStepArm)
    ->Args({20, 1, 0})
    ->Args({50, 1, 0})
    ->Args({20, 4, 0})
    ->Args({20, 1, 20})
    ->ArgNames({"step_iterations", "step_candidates", "window"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(300);

}  // namespace
}  // namespace glean::models
