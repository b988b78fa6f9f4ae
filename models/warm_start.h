// Warm-started plans (beyond the paper; docs/numerics.md sec. 15). A trained model holds the
// plan variables it inferred for every training sequence (GLean: A of every step; SI: its
// initial latent's). A plan started from those of the sequences that begin and end nearest the
// request needs far fewer iterations than one started from A = 0, the prior's mean, which is
// what makes a first motion within half a second possible.
#ifndef GLEAN_MODELS_WARM_START_H_
#define GLEAN_MODELS_WARM_START_H_

#include <vector>

#include "absl/status/status.h"
#include "models/plan_frames.h"
#include "models/plan_loop.h"

namespace glean::models {

// Every trained sequence by its distance to a request, nearest first (equal distances: the
// lower index first).
struct TrainedNeighbours {
  std::vector<int> sequences;
  std::vector<double> distances;  // in the same order
};

// The distance of trained sequence n to the request in `frames`: n's reconstruction from its
// trained plan variables with the posterior at its mean (every eps 0), decoded raw, as the
// squared Euclidean error of its frame 0 against frames.initial over every dim plus that of its
// frame T-1 against frames.goal over the goal dims (the dims a plan scores). One forward pass of
// all N sequences. REQUIRES: family.trained_sequences() > 0.
TrainedNeighbours NearestTrained(const PlanFamily& family, const PlanFrames& frames);

// Starts the loop's candidates from the nearest trained sequences (PlanLoop::StartFromTrained
// with NearestTrained's order). INVALID_ARGUMENT naming warm_start when the family holds none.
absl::Status StartFromNearestTrained(const PlanFamily& family, const PlanFrames& frames,
                                     PlanLoop* loop);

}  // namespace glean::models

#endif  // GLEAN_MODELS_WARM_START_H_
