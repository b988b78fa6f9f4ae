// An SVG picture of an episode: a top view of the workspace (discs, blocks where they started
// and ended, the paths of the blocks and of the gripper) and a side view (x against height).
#ifndef GLEAN_SIM_RENDER_H_
#define GLEAN_SIM_RENDER_H_

#include <string>

#include "sim/report.h"
#include "sim/scene.h"

namespace glean::sim {

// `report.frames` gives the paths (none are drawn when it is empty). A pure function.
std::string RenderEpisodeSvg(const Scene& scene, const EpisodeReport& report,
                             const std::string& title);

}  // namespace glean::sim

#endif  // GLEAN_SIM_RENDER_H_
