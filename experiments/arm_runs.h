// One run of the arm experiment (a model, a test sequence, a seed) as measured, and its line in
// runs.tsv, the experiment's append-only log that --resume reads back.
#ifndef GLEAN_EXPERIMENTS_ARM_RUNS_H_
#define GLEAN_EXPERIMENTS_ARM_RUNS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace glean::experiments {

struct ArmRun {
  std::string model;
  int64_t version = 0;
  std::string kind;  // "glean", "fm", "si"
  int test = 0;
  int run = 0;             // the plan's seed
  double rmse = 0;         // sensory dims 8-16 rescaled to [0, 1], every step
  double gd = 0;           // squared error at the last step, same dims and scale
  double kld_pq_sum = 0;   // over units, layers and steps
  double kld_pq_mean = 0;  // the same per step
  double plan_s = 0;       // planning time on the server
  bool success = false;    // in the simulator
  double placement_error_cm = 0;
  int clamped_values = 0;  // plan commands clamped into the joint limits before execution
  std::string failures;    // the simulator's failure kinds, comma-separated ("-": none)

  std::string Key() const;  // model, version, test and run
};

// The header line of runs.tsv, and one run as a line (no newline) and back. Parse errors name
// the field.
std::string ArmRunsHeader();
std::string ArmRunToLine(const ArmRun& run);
absl::StatusOr<ArmRun> ArmRunFromLine(absl::string_view line);

// Every complete line of a runs.tsv text; a torn last line (a crash mid-write) is dropped.
absl::StatusOr<std::vector<ArmRun>> ParseArmRuns(absl::string_view text);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_RUNS_H_
