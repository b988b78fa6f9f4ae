// One run of the arm experiment (a model, a test sequence, a seed, open or closed loop) as
// measured, and its line in runs.tsv, the experiment's append-only log that --resume reads back.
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
  // "open": the plan executed blind; "closed": replanned at every frame (--closed_loop). In a
  // closed run rmse and gd score the last step's plan.
  std::string mode = "open";
  double executed_rmse = 0;  // rmse and gd of the executed frames
  double executed_gd = 0;
  // Closed runs: control steps (observed frames 1..T-1), the server's step time and the
  // client's round trip per step (median, p99 over the run), steps past the step deadline, and
  // frames whose command reached a --real_time glean-sim late.
  int steps = 0;
  double step_s_median = 0, step_s_p99 = 0;
  double round_trip_s_median = 0, round_trip_s_p99 = 0;
  int deadline_misses = 0;
  int late_frames = 0;
  // --perturb: perturbations the simulator applied, and those it did not (the block was held).
  int perturbations_applied = 0;
  int perturbations_not_applied = 0;
  // The first grasp: its frame (-1: none) and where the block sat along (x) and across (y) the
  // fingers, in the gripper frame, cm.
  int grasp_frame = -1;
  double grasp_offset_x_cm = 0, grasp_offset_y_cm = 0;

  std::string Key() const;  // model, version, test and run: the job, whatever its mode
};

// The header line of runs.tsv, and one run as a line (no newline) and back. Parse errors name
// the field. Lines and files written before the mode column existed (14 fields) read as open
// runs; those written before the grasp columns (26 fields) read with no grasp.
std::string ArmRunsHeader();
std::string ArmRunToLine(const ArmRun& run);
absl::StatusOr<ArmRun> ArmRunFromLine(absl::string_view line);

// Every complete line of a runs.tsv text; a torn last line (a crash mid-write) is dropped.
absl::StatusOr<std::vector<ArmRun>> ParseArmRuns(absl::string_view text);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_RUNS_H_
