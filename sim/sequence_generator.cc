#include "sim/sequence_generator.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "base/counter_rng.h"
#include "base/status_macros.h"

namespace glean::sim {

absl::StatusOr<GeneratedSequence> GenerateSequence(const ArmModel& arm, uint64_t seed, int split,
                                                   int index, const SceneSpread& spread,
                                                   const DemoOptions& demo, int* rejected) {
  const Task task = TaskByIndex(index);
  for (int attempt = 0; attempt < 20; ++attempt) {
    const uint64_t scene_seed =
        Mix64(Mix64(Mix64(seed) ^ static_cast<uint64_t>(split)) ^ Mix64(index * 64 + attempt));
    ASSIGN_OR_RETURN(Scene scene, SampleScene(arm, scene_seed, task, spread));
    absl::StatusOr<Demonstration> d = Demonstrate(arm, scene, demo);
    if (!d.ok() && d.status().code() != absl::StatusCode::kFailedPrecondition) return d.status();
    if (!d.ok() || !d->report.success) {
      ++*rejected;
      continue;
    }
    GeneratedSequence g;
    g.sequence.scene = scene;
    g.sequence.scene_seed = scene_seed;
    g.sequence.grasp_frame = d->grasp_frame;
    g.sequence.last_moving_frame = d->last_moving_frame;
    g.sequence.frames = std::move(d->frames);
    g.report = std::move(d->report);
    return g;
  }
  return absl::InternalError(
      absl::StrCat("split ", split, " sequence ", index, ": 20 scenes in a row failed"));
}

}  // namespace glean::sim
