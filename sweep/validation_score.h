// A trial's figures on the sweep's validation sequences: plan generation from each sequence's
// first frame to its last frame's goal dims, as the experiments plan (docs/sweeps.md).
#ifndef GLEAN_SWEEP_VALIDATION_SCORE_H_
#define GLEAN_SWEEP_VALIDATION_SCORE_H_

#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "glean/v1/sweep.pb.h"
#include "models/eigen_types.h"
#include "models/model.h"
#include "models/plan.h"

namespace glean::sweep {

// The RMSE over every step and the squared error at the last step of `plan` against `truth`, on
// the model's goal dims, each rescaled to [0, 1] by its codec range (the 2D task's raw units; the
// arm experiment's sensory scale).
struct PlanFigures {
  double rmse = 0, gd = 0;
};
PlanFigures ScorePlan(const models::Model& model, const models::Trajectory& plan,
                      const models::Trajectory& truth);

// Called with each plan as it is made and the index of its validation sequence; an error stops
// the scoring.
using PlanVisitor = std::function<absl::Status(int sequence, const models::PlanResult& plan)>;

// Plans `scoring.runs` times (seeds 0..runs-1) for every validation sequence and averages the
// figures: rmse, gd, kld_pq and plans of the result (the training fields are the caller's).
absl::StatusOr<glean::v1::SweepTrialResult> ScoreOnValidation(
    const models::Model& model, const std::vector<models::Trajectory>& validation,
    const glean::v1::SweepScoring& scoring, int threads, const PlanVisitor& visit = nullptr);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_VALIDATION_SCORE_H_
