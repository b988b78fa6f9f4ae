// The 2D experiment's report: tables (Markdown and CSV) beside the paper's, results.json and SVG
// plots.
#ifndef GLEAN_EXPERIMENTS_BRANCHING_REPORT_H_
#define GLEAN_EXPERIMENTS_BRANCHING_REPORT_H_

#include <vector>

#include "absl/status/status.h"
#include "experiments/branching_experiment.h"
#include "experiments/branching_results.h"
#include "models/network_spec.h"

namespace glean::experiments {

// Writes into ex.out_dir and prints the tables. `spec` is the models' shared architecture.
absl::Status WriteBranchingReport(const BranchingExperiment& ex, const models::NetworkSpec& spec,
                                  const std::vector<ModelResults>& results,
                                  const std::vector<models::Trajectory>& tests,
                                  const std::vector<models::Trajectory>& centers);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_BRANCHING_REPORT_H_
