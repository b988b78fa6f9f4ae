// The closed loop's kept trajectories (run 0 of the first tests: the executed frames and every
// step's plan, <out>/runs/<model>_v<N>_test<K>_closedloop_{executed,steps}.csv) and closed_loop.svg
// drawn from them: planned against executed, with the replanned futures fanning out over time.
#ifndef GLEAN_EXPERIMENTS_ARM_CLOSED_LOOP_PLOT_H_
#define GLEAN_EXPERIMENTS_ARM_CLOSED_LOOP_PLOT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/planner_client.h"
#include "experiments/arm_look_ahead.h"
#include "experiments/arm_runs.h"

namespace glean::experiments {

// Run 0 of this many first tests keeps every step's plan for closed_loop.svg.
constexpr int kClosedLoopPlottedTests = 3;

// `plans[t]`: the plan after frame t was observed (plans[0] the first plan), each [T, 17].
absl::Status SaveClosedLoopTrajectories(const std::string& out_dir, const ArmRun& run,
                                        const client::Trajectory& executed,
                                        const std::vector<client::Trajectory>& plans);

// closed_loop.svg, one row per kept (model, test): the gripper's and the task block's top view
// and their height over time, executed (solid), the first plan (dashed) and each step's future
// (frames t+1..T-1, thin, darker as t grows). Returns whether there was anything to draw.
absl::StatusOr<bool> WriteClosedLoopPlot(const std::string& out_dir,
                                         const std::vector<client::ModelInfo>& models,
                                         const std::vector<ArmTestCase>& tests);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_CLOSED_LOOP_PLOT_H_
