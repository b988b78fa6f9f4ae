// The arm experiment's report: the paper's tables exp2, exp2sim, exp2cmp and exp2cmpsim beside
// ours (Markdown and CSV), results.json, and SVG plots of plans and executed episodes.
#ifndef GLEAN_CLIENT_ARM_REPORT_H_
#define GLEAN_CLIENT_ARM_REPORT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/arm_experiment.h"
#include "client/arm_look_ahead.h"
#include "client/arm_runs.h"
#include "client/planner_client.h"
#include "client/simulator_client.h"
#include "models/eigen_types.h"

namespace glean::cli {

// The models compared in exp2cmp, exp2cmpsim and exp2compare: FM, SI and one GLean model
// (ex.compare_glean, or the one named "intermediate").
std::vector<client::ModelInfo> ComparisonSet(const ArmExperiment& ex,
                                             const std::vector<client::ModelInfo>& models);

// Keeps a run's plan and executed frames for the plots: <out>/runs/<model>_v<N>_test<K>_*.csv.
absl::Status SaveRunTrajectories(const std::string& out_dir, const ArmRun& run,
                                 const client::Trajectory& plan,
                                 const client::Trajectory& executed);

// Writes tables.md, tables.csv, results.json and the plots into ex.out_dir and prints the tables.
absl::Status WriteArmReport(const ArmExperiment& ex, const std::vector<client::ModelInfo>& models,
                            const std::vector<ArmTestCase>& tests, const client::SimulatorInfo& sim,
                            const std::vector<ArmRun>& runs,
                            const std::vector<LookAheadRun>& look_ahead);

}  // namespace glean::cli

#endif  // GLEAN_CLIENT_ARM_REPORT_H_
