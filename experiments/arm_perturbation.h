// The arm experiment's moved-block test (--perturb FRAME:CM): which block moves, which way and
// when.
#ifndef GLEAN_EXPERIMENTS_ARM_PERTURBATION_H_
#define GLEAN_EXPERIMENTS_ARM_PERTURBATION_H_

#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "client/simulator_client.h"

namespace glean::experiments {

struct PerturbSpec {
  int frame = 0;  // 0: none
  double cm = 0;
};

// "8:3": frame 8, 3 cm; "" or "0:0": none. The error names the flag and the value.
absl::StatusOr<PerturbSpec> ParsePerturb(absl::string_view text);

// The scene's task block moved `spec.cm` along y, away from the other block (+y when they share
// a y), or the other way when that would put the block's footprint off the table; nothing for
// spec.frame 0 or a scene without a task. The same for every model and run of a test.
std::vector<client::Perturbation> TaskBlockPerturbations(const PerturbSpec& spec,
                                                         const client::SimScene& scene,
                                                         const client::SimulatorInfo& sim);

}  // namespace glean::experiments

#endif  // GLEAN_EXPERIMENTS_ARM_PERTURBATION_H_
