// A sweep's report in its directory: report.md (for people), report.csv (one row per trial,
// figures only, so that two runs of one sweep compare byte for byte), report.json (everything,
// timings included) and validation.svg (the validation figures against layer 1's meta-prior).
#ifndef GLEAN_SWEEP_SWEEP_REPORT_H_
#define GLEAN_SWEEP_SWEEP_REPORT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "glean/v1/sweep.pb.h"
#include "sweep/selection.h"

namespace glean::sweep {

// `refit`, when given, is the winner's refit (its training figures), reported in its own section.
absl::Status WriteSweepReport(const std::string& dir, const glean::v1::SweepPlan& plan,
                              const std::vector<glean::v1::SweepTrialResult>& results,
                              const Selection& selection,
                              const glean::v1::SweepTrialResult* refit = nullptr);

// report.csv's text: a header and one line per trial in index order, every figure printed with
// 17 significant digits.
std::string SweepCsv(const glean::v1::SweepPlan& plan,
                     const std::vector<glean::v1::SweepTrialResult>& results, int winner_trial);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_SWEEP_REPORT_H_
