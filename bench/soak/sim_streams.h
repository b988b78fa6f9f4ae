// The simulator side of the soak: one stream thread sends episodes to glean-sim back to back,
// the shipped arm test demonstrations in turn: three of every four by ExecutePlan, the fourth
// stepped frame by frame through StartEpisode.
#ifndef GLEAN_BENCH_SOAK_SIM_STREAMS_H_
#define GLEAN_BENCH_SOAK_SIM_STREAMS_H_

#include <atomic>
#include <string>
#include <vector>

#include "bench/soak/arm_episodes.h"
#include "bench/soak/soak_recorder.h"
#include "client/simulator_client.h"

namespace glean::soak {

// Sends episodes until `stop`, recording each; `stream` staggers where in `episodes` it starts.
// Runs on its own thread; `sim` and `recorder` are shared and thread-safe.
void RunSimStream(client::Simulator* sim, const std::vector<ArmEpisode>& episodes, int stream,
                  const std::atomic<bool>& stop, Recorder* recorder);

}  // namespace glean::soak

#endif  // GLEAN_BENCH_SOAK_SIM_STREAMS_H_
