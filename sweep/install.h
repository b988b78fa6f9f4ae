// `glean sweep --install REPO/NAME`: the winner into a model repository as the next version of
// NAME, with the sweep id, the trial, the grid and the reason in its provenance.
#ifndef GLEAN_SWEEP_INSTALL_H_
#define GLEAN_SWEEP_INSTALL_H_

#include <string>

#include "absl/status/statusor.h"
#include "glean/v1/sweep.pb.h"
#include "sweep/selection.h"

namespace glean::sweep {

// INVALID_ARGUMENT unless `target` is REPO/NAME with NAME of letters, digits, '_' and '-'.
absl::Status CheckInstallTarget(const std::string& target);

// Writes REPO/NAME/<version>/model.pb (named NAME) and config.textproto, the version one past
// the highest there; returns the model file's path. NAME may hold letters, digits, '_', '-'.
// With `refit`, the model is the winner's refit (trials/<RefitIndex>) rather than its trial.
absl::StatusOr<std::string> InstallWinner(const std::string& dir, const glean::v1::SweepPlan& plan,
                                          const Selection& selection, const std::string& target,
                                          bool refit = false);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_INSTALL_H_
