// `glean experiment branching`: the paper's 2D experiment (sec. 3.1) with tables and plots.
#ifndef GLEAN_EXPERIMENTS_BRANCHING_EXPERIMENT_H_
#define GLEAN_EXPERIMENTS_BRANCHING_EXPERIMENT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"

namespace glean::experiments {

struct BranchingExperiment {
  std::vector<std::string> model_paths;  // model.pb files, e.g. weak, intermediate, strong
  std::string test_dir;                  // test sequences (*.csv, one per file)
  std::string center_dir;                // centre-goal sequences; empty: skipped
  std::string train_data;                // for the plot of the training data; empty: skipped
  std::string out_dir;
  int runs = 10;
  int target_sequence = 0;  // a left-goal training sequence, for target regeneration
  int threads = 0;
  // Beyond the paper: the plans' iterations and candidates (0: the model's defaults; warm, its
  // warm defaults where it has them), started warm (models/warm_start.h), stopped by the rule.
  int iterations = 0;
  int candidates = 0;
  bool warm_start = false;
  int stop_window = 0;
};

// Writes <out>/tables.md, tables.csv, results.json and SVG plots; prints the tables.
absl::Status RunBranchingExperiment(const BranchingExperiment& experiment);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_BRANCHING_EXPERIMENT_H_
