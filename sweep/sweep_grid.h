// The trials of a meta-prior sweep: its grid (meta-prior per layer, w_I) crossed with its seeds.
#ifndef GLEAN_SWEEP_SWEEP_GRID_H_
#define GLEAN_SWEEP_SWEEP_GRID_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "glean/v1/model.pb.h"
#include "glean/v1/sweep.pb.h"

namespace glean::sweep {

// The most trials one sweep may hold: a grid past it is a mistake, not a sweep.
constexpr int kMaxTrials = 10000;

// The values of one axis: listed, or a log range. Every value is finite and in [0, 1000]; a log
// range needs 0 < from, to and 1 <= count <= 1000. Errors name `field` and the value.
absl::StatusOr<std::vector<double>> GridValues(const glean::v1::ValueGrid& grid,
                                               absl::string_view field);

// Every trial, in order: settings with layer 1's meta-prior outermost (as the grid lists it),
// then the other layers' own grids, then w_I; each setting's seeds innermost. Layers the config
// does not name keep the base config's ratio to layer 1.
absl::StatusOr<std::vector<glean::v1::SweepTrial>> ExpandTrials(
    const glean::v1::SweepConfig& config, const glean::v1::TrainConfig& base);

// The grid in words, for the report and a chosen model's provenance:
// "w1 in {1e-05, ..., 0.2} (6 values), w2 = 0.5 x w1, w_I = 0.01, seeds {0, 1, 2}".
std::string GridInWords(const glean::v1::SweepConfig& config, const glean::v1::TrainConfig& base);

}  // namespace glean::sweep

#endif  // GLEAN_SWEEP_SWEEP_GRID_H_
