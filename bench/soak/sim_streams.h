// The simulator side of the soak: one stream thread sends episodes to glean-sim back to back,
// the shipped arm test demonstrations in turn: three of every four by ExecutePlan, the fourth
// stepped frame by frame through StartEpisode.
#ifndef GLEAN_BENCH_SOAK_SIM_STREAMS_H_
#define GLEAN_BENCH_SOAK_SIM_STREAMS_H_

#include <atomic>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bench/soak/soak_recorder.h"
#include "client/simulator_client.h"

namespace glean::soak {

// One demonstration: its scene and its 80 x 17 frames in raw units.
struct SimEpisode {
  client::SimScene scene;
  client::Trajectory plan;
};

// The demonstrations of `dir`/test.csv and test_scenes.csv (data/arm or data/arm_refspread);
// the reader's error, or NOT_FOUND naming `dir` when it holds none.
absl::StatusOr<std::vector<SimEpisode>> LoadSimEpisodes(const std::string& dir);

// Sends episodes until `stop`, recording each; `stream` staggers where in `episodes` it starts.
// Runs on its own thread; `sim` and `recorder` are shared and thread-safe.
void RunSimStream(client::Simulator* sim, const std::vector<SimEpisode>& episodes, int stream,
                  const std::atomic<bool>& stop, Recorder* recorder);

}  // namespace glean::soak

#endif  // GLEAN_BENCH_SOAK_SIM_STREAMS_H_
