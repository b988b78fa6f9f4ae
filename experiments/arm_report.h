// The arm experiment's report: the paper's tables exp2, exp2sim, exp2cmp and exp2cmpsim beside
// ours (Markdown and CSV), results.json, and SVG plots of plans and executed episodes.
#ifndef GLEAN_EXPERIMENTS_ARM_REPORT_H_
#define GLEAN_EXPERIMENTS_ARM_REPORT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/planner_client.h"
#include "client/simulator_client.h"
#include "experiments/arm_experiment.h"
#include "experiments/arm_look_ahead.h"
#include "experiments/arm_runs.h"
#include "models/eigen_types.h"

namespace glean::experiments {

// The models compared in exp2cmp, exp2cmpsim and exp2compare: FM, SI and one GLean model
// (ex.compare_glean, or the last served one with the paper's intermediate meta-prior).
std::vector<client::ModelInfo> ComparisonSet(const ArmExperiment& ex,
                                             const std::vector<client::ModelInfo>& models);

// Writes tables.md, tables.csv, results.json and the plots into ex.out_dir and prints the tables.
absl::Status WriteArmReport(const ArmExperiment& ex, const std::vector<client::ModelInfo>& models,
                            const std::vector<ArmTestCase>& tests, const client::SimulatorInfo& sim,
                            const std::vector<ArmRun>& runs,
                            const std::vector<LookAheadRun>& look_ahead);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_REPORT_H_
