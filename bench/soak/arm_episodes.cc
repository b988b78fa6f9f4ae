#include "bench/soak/arm_episodes.h"

#include "absl/strings/str_cat.h"
#include "sim/arm_dataset.h"
#include "sim/arm_frame.h"

namespace glean::soak {

std::vector<double> ArmEpisode::Commands(int k) const {
  const auto row = plan.values.begin() + static_cast<long>(k) * plan.dims();
  return std::vector<double>(row, row + 8);
}

absl::StatusOr<std::vector<ArmEpisode>> LoadArmEpisodes(const std::string& dir) {
  absl::StatusOr<std::vector<sim::ArmSequence>> demos = sim::ReadArmDataset(dir, "test");
  if (!demos.ok()) return demos.status();
  if (demos->empty()) return absl::NotFoundError(absl::StrCat("data: no demonstrations in ", dir));
  std::vector<ArmEpisode> out;
  for (const sim::ArmSequence& d : *demos) {
    ArmEpisode e;
    for (const auto& b : d.scene.block_xy_cm) e.scene.blocks_cm.emplace_back(b.x(), b.y());
    for (const auto& c : d.scene.disc_xy_cm) e.scene.discs_cm.emplace_back(c.x(), c.y());
    e.scene.task_block = d.scene.task.block;
    e.scene.task_disc = d.scene.task.disc;
    e.plan.steps = static_cast<int>(d.frames.rows());
    for (int j = 0; j < d.frames.cols(); ++j) e.plan.names.push_back(sim::kDimNames[j]);
    e.plan.units.assign(e.plan.names.size(), "");
    for (int k = 0; k < d.frames.rows(); ++k) {
      for (int j = 0; j < d.frames.cols(); ++j) e.plan.values.push_back(d.frames(k, j));
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace glean::soak
