// The shipped arm test demonstrations as the simulator client takes them: a scene and a plan of
// 80 x 17 frames in raw units each, for the benches that drive glean-sim.
#ifndef GLEAN_BENCH_SOAK_ARM_EPISODES_H_
#define GLEAN_BENCH_SOAK_ARM_EPISODES_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/simulator_client.h"

namespace glean::soak {

// One demonstration: its scene and its frames.
struct ArmEpisode {
  client::SimScene scene;
  client::Trajectory plan;

  // The 8 commanded values (joints and gripper) of frame `k`.
  std::vector<double> Commands(int k) const;
};

// The demonstrations of `dir`/test.csv and test_scenes.csv (data/arm or data/arm_refspread);
// the reader's error, or NOT_FOUND naming `dir` when it holds none.
absl::StatusOr<std::vector<ArmEpisode>> LoadArmEpisodes(const std::string& dir);

}  // namespace glean::soak

#endif  // GLEAN_BENCH_SOAK_ARM_EPISODES_H_
