// glean-sim replay: executes every demonstration of a dataset as a plan in its own scene and
// scores it.
#ifndef GLEAN_SIM_REPLAY_COMMAND_H_
#define GLEAN_SIM_REPLAY_COMMAND_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/episode.h"

namespace glean::sim {

struct ReplayCommand {
  std::string data_dir;
  std::vector<std::string> splits = {"train", "test"};
  EpisodeOptions episode;
  // Replay each plan as a model would give it back at best: softmax-encoded with ArmCodec() and
  // decoded by expectation (which pulls values toward the middle of the range).
  bool through_codec = false;
};

struct ReplaySummary {
  int episodes = 0;
  int successes = 0;
  double mean_placement_error_cm = 0;
  double max_placement_error_cm = 0;
  double wall_s = 0;
  double simulated_s = 0;
};

// Replays one split; prints each failure to stdout.
absl::StatusOr<ReplaySummary> ReplaySplit(const std::string& data_dir, const std::string& split,
                                          const EpisodeOptions& options, bool through_codec);

// Replays every split present, printing a summary line per split and one for all.
absl::Status RunReplay(const ReplayCommand& command);

}  // namespace glean::sim

#endif  // GLEAN_SIM_REPLAY_COMMAND_H_
