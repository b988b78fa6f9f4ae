// The closed-loop table of the arm experiment: per model, its closed runs beside the open runs of
// the same jobs (success, error at goal, RMSE, GD, replanning time per step, deadline misses,
// late frames, clamps, perturbations).
#ifndef GLEAN_EXPERIMENTS_ARM_CLOSED_LOOP_TABLE_H_
#define GLEAN_EXPERIMENTS_ARM_CLOSED_LOOP_TABLE_H_

#include <string>
#include <vector>

#include "client/planner_client.h"
#include "experiments/arm_runs.h"

namespace glean::experiments {

// One model's runs of one mode, over the jobs that ran closed loop.
struct LoopSummary {
  const client::ModelInfo* info = nullptr;
  std::string mode;  // "open", "closed"
  int runs = 0;      // seeds
  int episodes = 0, successes = 0;
  double error_cm = 0, error_cm_sem = 0;  // placement error of the successes: mean, sem
  double rmse = 0, gd = 0;                // of the plans (closed: the last step's), mean
  double executed_rmse = 0, executed_gd = 0;
  // Closed runs: the median of the runs' median step times and the highest of their p99s, on
  // the server (step) and at the client (round trip); totals of the counts.
  double step_s_median = 0, step_s_p99 = 0;
  double round_trip_s_median = 0, round_trip_s_p99 = 0;
  int steps = 0, deadline_misses = 0, late_frames = 0;
  int clamped_values = 0;
  int perturbations_applied = 0, perturbations_not_applied = 0;
};

// For every model with closed runs: its open summary, then its closed one, over the jobs that
// have a closed run; `models` in table order. Empty for an open-loop-only experiment.
std::vector<LoopSummary> SummariseLoops(const std::vector<client::ModelInfo>& models,
                                        const std::vector<ArmRun>& runs);

// The Markdown section (heading, table, notes); "" for no summaries.
std::string ClosedLoopTableMd(const std::vector<LoopSummary>& summaries);

// The columns tables.csv gains for the closed-loop rows, each summary's full CSV row (table
// "closed_loop") under the widened header, and the blank cells every other row ends with.
std::string ClosedLoopCsvColumns();
std::string ClosedLoopCsvRow(const LoopSummary& s);
std::string ClosedLoopCsvBlanks();

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_CLOSED_LOOP_TABLE_H_
