#include "sim/render_command.h"

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "sim/arm_dataset.h"
#include "sim/render.h"

namespace glean::sim {

absl::Status RunRender(const RenderCommand& c) {
  if (c.data_dir.empty() || c.out_path.empty()) {
    return absl::InvalidArgumentError("--data and --out are required");
  }
  GLEAN_ASSIGN_OR_RETURN(std::vector<ArmSequence> seqs, ReadArmDataset(c.data_dir, c.split));
  if (c.index < 0 || c.index >= static_cast<int>(seqs.size())) {
    return absl::InvalidArgumentError(
        absl::StrCat("--index ", c.index, ": ", c.split, " has ", seqs.size(), " sequences"));
  }
  EpisodeOptions options = c.episode;
  options.record_frames = true;
  const ArmModel arm;
  const ArmSequence& s = seqs[c.index];
  GLEAN_ASSIGN_OR_RETURN(EpisodeReport r, ExecutePlan(arm, s.scene, s.frames, options));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(
      c.out_path, RenderEpisodeSvg(s.scene, r, absl::StrCat(c.split, " ", c.index))));
  std::printf("%s %d: %s, placement error %.2f cm; wrote %s\n", c.split.c_str(), c.index,
              r.success ? "success" : "failure", r.placement_error_cm, c.out_path.c_str());
  return absl::OkStatus();
}

}  // namespace glean::sim
