// Demonstrations for the arm task drawn reproducibly from a seed: the scene of a sequence, its
// demonstration, and a redraw while the demonstration fails. Shared by `glean-sim generate`
// (the dataset files) and the SimulatorService (demonstrations streamed to a client).
#ifndef GLEAN_SIM_SEQUENCE_GENERATOR_H_
#define GLEAN_SIM_SEQUENCE_GENERATOR_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "sim/arm_model.h"
#include "sim/demonstrator.h"
#include "sim/layout.h"
#include "sim/report.h"
#include "sim/scene.h"

namespace glean::sim {

// One demonstration as a dataset keeps it.
struct ArmSequence {
  Scene scene;
  uint64_t scene_seed = 0;
  int grasp_frame = -1;
  int last_moving_frame = -1;
  FrameMatrix frames;  // [80, 17]
};

// One demonstration and its own execution's report.
struct GeneratedSequence {
  ArmSequence sequence;
  EpisodeReport report;
};

// Sequence `index` of split `split` (0 train, 1 test) from `seed`: the task TaskByIndex(index),
// the scene seed a hash of (seed, split, index, attempt), redrawn with the next attempt (at most
// 20) while the demonstration fails; `rejected` counts the redraws. Deterministic.
absl::StatusOr<GeneratedSequence> GenerateSequence(const ArmModel& arm, uint64_t seed, int split,
                                                   int index, const SceneSpread& spread,
                                                   const DemoOptions& demo, int* rejected);

}  // namespace glean::sim

#endif  // GLEAN_SIM_SEQUENCE_GENERATOR_H_
