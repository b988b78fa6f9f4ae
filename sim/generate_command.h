// glean-sim generate: demonstration datasets for the arm task.
#ifndef GLEAN_SIM_GENERATE_COMMAND_H_
#define GLEAN_SIM_GENERATE_COMMAND_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/arm_dataset.h"
#include "sim/arm_model.h"
#include "sim/demonstrator.h"
#include "sim/scene.h"
#include "sim/sequence_generator.h"

namespace glean::sim {

struct GenerateCommand {
  int train = 120;
  int test = 20;
  uint64_t seed = 0;
  std::string out_dir;
  SceneSpread spread;
  DemoOptions demo;
  DemoVariationRanges variation;
};

// `count` demonstrations of split `split` (0 train, 1 test) from `seed`, the tasks cycling
// through TaskByIndex(0..3). Sequence i's scene seed is a hash of (seed, split, i, attempt); a
// scene whose demonstration fails is redrawn with the next attempt (at most 20). `rejected`
// counts the redraws. Deterministic.
absl::StatusOr<std::vector<ArmSequence>> GenerateSplit(const ArmModel& arm, uint64_t seed,
                                                       int split, int count,
                                                       const SceneSpread& spread,
                                                       const DemoOptions& demo, int* rejected,
                                                       const DemoVariationRanges& variation = {});

// Writes train and test into out_dir, printing a progress line to stderr and a summary to stdout.
// Every dataset also gets generation.txt, the command line that makes it again.
absl::Status RunGenerate(const GenerateCommand& command);

}  // namespace glean::sim

#endif  // GLEAN_SIM_GENERATE_COMMAND_H_
