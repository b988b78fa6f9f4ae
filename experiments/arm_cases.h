// Arm demonstrations with their scenes, as glean-sim generate writes them: <split>.csv (the
// sequences, raw) and <split>_scenes.csv (task and object positions per sequence).
#ifndef GLEAN_EXPERIMENTS_ARM_CASES_H_
#define GLEAN_EXPERIMENTS_ARM_CASES_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "experiments/arm_look_ahead.h"

namespace glean::experiments {

// One case per sequence, in order. Errors name the file, the line and the column.
absl::StatusOr<std::vector<ArmTestCase>> LoadArmCases(const std::string& csv_path,
                                                      const std::string& scenes_path);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_CASES_H_
