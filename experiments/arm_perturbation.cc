#include "experiments/arm_perturbation.h"

#include <cmath>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace glean::experiments {

absl::StatusOr<PerturbSpec> ParsePerturb(absl::string_view text) {
  PerturbSpec spec;
  if (text.empty()) return spec;
  std::vector<absl::string_view> parts = absl::StrSplit(text, ':');
  if (parts.size() != 2 || !absl::SimpleAtoi(parts[0], &spec.frame) ||
      !absl::SimpleAtod(parts[1], &spec.cm) || !std::isfinite(spec.cm) || spec.frame < 0 ||
      spec.cm < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("perturb = '", text, "'; need FRAME:CM, e.g. 8:3 (frame >= 0, cm >= 0)"));
  }
  return spec;
}

std::vector<client::Perturbation> TaskBlockPerturbations(const PerturbSpec& spec,
                                                         const client::SimScene& scene,
                                                         const client::SimulatorInfo& sim) {
  const int b = scene.task_block;
  if (spec.frame <= 0 || b < 0 || b >= static_cast<int>(scene.blocks_cm.size()) ||
      scene.blocks_cm.size() < 2) {
    return {};
  }
  const double y = scene.blocks_cm[b].second;
  const double other_y = scene.blocks_cm[1 - b].second;
  double dy = y >= other_y ? spec.cm : -spec.cm;
  const double half = sim.block_size_cm / 2;
  if (y + dy + half > sim.table_y_max_cm || y + dy - half < sim.table_y_min_cm) dy = -dy;
  client::Perturbation p;
  p.frame = spec.frame;
  p.block = b;
  p.dx_cm = 0;
  p.dy_cm = dy;
  return {p};
}

}  // namespace glean::experiments
