// The arm experiment's one-step look-ahead comparison (the paper's Table exp2compare): each
// model's prediction of the next frame of every test demonstration, given the demonstration up
// to now (models/look_ahead.h), scored on the sensory dims. It runs on the model files the
// planners serve, in this process.
#ifndef GLEAN_EXPERIMENTS_ARM_LOOK_AHEAD_H_
#define GLEAN_EXPERIMENTS_ARM_LOOK_AHEAD_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/planner_client.h"
#include "client/simulator_client.h"
#include "models/eigen_types.h"

namespace glean::experiments {

// A test sequence: the demonstration (ground truth, [80, 17] raw) and its scene.
struct ArmTestCase {
  models::Trajectory truth;
  client::SimScene scene;
};

// One model on one test: the RMSE of the predictions of frames 1..T-1 on the sensory dims 8-16,
// rescaled to [0, 1] by the codec range.
struct LookAheadRun {
  std::string model;
  int64_t version = 0;
  std::string kind;
  int test = 0;
  double rmse = 0;
  double seconds = 0;
};

// Scores every model on every test, reading <repository>/<name>/<version>/model.pb; the file must
// be the model served (same name, kind and dataset digest). `out_dir`/look_ahead.tsv keeps each
// result as it finishes; with `resume` the ones already there are not recomputed.
absl::StatusOr<std::vector<LookAheadRun>> RunLookAhead(const std::string& repository,
                                                       const std::vector<client::ModelInfo>& models,
                                                       const std::vector<ArmTestCase>& tests,
                                                       int iterations, const std::string& out_dir,
                                                       bool resume);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_LOOK_AHEAD_H_
