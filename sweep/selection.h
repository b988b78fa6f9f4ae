// Choosing a sweep's winner: its settings' figures over their seeds, and the setting and trial
// the criterion picks, with the reason in words.
#ifndef GLEAN_SWEEP_SELECTION_H_
#define GLEAN_SWEEP_SELECTION_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "glean/v1/sweep.pb.h"

namespace glean::sweep {

struct Selection {
  std::vector<glean::v1::SweepSettingSummary> settings;  // in setting order
  int winner_setting = 0;
  int winner_trial = 0;
  std::string criterion;  // in words
  std::string why;
};

// The criterion in words, e.g. "lowest mean validation RMSE over the setting's seeds (ties:
// lower mean GD); within the setting, its trial with the lowest RMSE".
std::string CriterionInWords(glean::v1::SweepCriterion criterion);

// `results` holds one result per trial of `plan`, in any order. FAILED_PRECONDITION naming the
// trials without a result.
absl::StatusOr<Selection> SelectWinner(const glean::v1::SweepPlan& plan,
                                       const std::vector<glean::v1::SweepTrialResult>& results);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_SELECTION_H_
