// A 17-dim trial's figures on the validation split with success in glean-sim: every plan (as
// validation_score.h makes them) executed open loop in the held-out sequence's scene.
#ifndef GLEAN_SWEEP_SIM_SCORE_H_
#define GLEAN_SWEEP_SIM_SCORE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "glean/v1/sweep.pb.h"
#include "models/eigen_types.h"
#include "models/model.h"

namespace glean::sweep {

// `scenes_path`: the held-out sequences' scenes (data/validation_scenes.csv). The plan's command
// dims are clamped into the simulator's limits before execution, as the arm experiment does.
absl::StatusOr<glean::v1::SweepTrialResult> ScoreInSimulator(
    const models::Model& model, const std::vector<models::Trajectory>& validation,
    const std::string& scenes_path, const glean::v1::SweepScoring& scoring, int threads,
    const std::string& sim_address);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_SIM_SCORE_H_
