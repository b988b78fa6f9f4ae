// glean-sim render: executes one sequence of a dataset in its scene and writes an SVG of it.
#ifndef GLEAN_SIM_RENDER_COMMAND_H_
#define GLEAN_SIM_RENDER_COMMAND_H_

#include <string>

#include "absl/status/status.h"
#include "sim/episode.h"

namespace glean::sim {

struct RenderCommand {
  std::string data_dir;
  std::string split = "train";
  int index = 0;
  std::string out_path;
  EpisodeOptions episode;
};

absl::Status RunRender(const RenderCommand& command);

}  // namespace glean::sim

#endif  // GLEAN_SIM_RENDER_COMMAND_H_
