// The arm experiment's kept trajectories (run 0 of each test: its plan and its executed frames,
// <out>/runs/<model>_v<N>_test<K>_{plan,executed}.csv) and the SVG plots drawn from them.
#ifndef GLEAN_EXPERIMENTS_ARM_PLOTS_H_
#define GLEAN_EXPERIMENTS_ARM_PLOTS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/planner_client.h"
#include "client/simulator_client.h"
#include "experiments/arm_look_ahead.h"
#include "experiments/arm_runs.h"
#include "models/eigen_types.h"

namespace glean::experiments {

// <out>/runs/<model>_v<N>_test<K>_<what>.csv: where a kept trajectory lives.
std::string RunTrajectoryPath(const std::string& out_dir, const std::string& model, int64_t version,
                              int test, const char* what);

// A client trajectory as a matrix [steps, dims].
models::Trajectory ToMatrix(const client::Trajectory& t);

// Keeps a run's plan and executed frames (when it has any).
absl::Status SaveRunTrajectories(const std::string& out_dir, const ArmRun& run,
                                 const client::Trajectory& plan,
                                 const client::Trajectory& executed);

// A kept trajectory; `what` is "plan" or "executed". nullopt when it was not kept or does not
// read as one sequence.
std::optional<models::Trajectory> ReadRunTrajectory(const std::string& out_dir,
                                                    const std::string& model, int64_t version,
                                                    int test, const char* what);

// plan_generation.svg (the first test's plans, one column per model and the ground truth: the
// paper's Fig. exp2plangen) and executed_top_view.svg (up to four executed episodes per model,
// from above), from what the runs kept; `models` in table order.
absl::Status WriteArmPlots(const std::string& out_dir, const std::vector<client::ModelInfo>& models,
                           const std::vector<ArmTestCase>& tests, const client::SimulatorInfo& sim);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_PLOTS_H_
