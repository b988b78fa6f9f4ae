#include "experiments/arm_perturbation.h"

#include <cmath>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/counter_rng.h"
#include "sim/arm_frame.h"

namespace glean::experiments {

absl::StatusOr<PerturbSpec> ParsePerturb(absl::string_view text) {
  PerturbSpec spec;
  if (text.empty()) return spec;
  auto refuse = [&] {
    return absl::InvalidArgumentError(absl::StrCat(
        "perturb = '", absl::CHexEscape(text),
        "'; need FRAME:CM (e.g. 8:3, frame >= 0, cm >= 0), joints:DEG (e.g. joints:1, 0..10 "
        "deg) or both, comma-separated"));
  };
  bool moved = false, noisy = false;
  for (absl::string_view item : absl::StrSplit(text, ',')) {
    std::vector<absl::string_view> parts = absl::StrSplit(item, ':');
    if (parts.size() != 2) return refuse();
    if (parts[0] == "joints") {
      if (noisy || !absl::SimpleAtod(parts[1], &spec.joint_noise_deg) ||
          !(spec.joint_noise_deg >= 0 && spec.joint_noise_deg <= 10)) {
        return refuse();
      }
      noisy = true;
      continue;
    }
    if (moved || !absl::SimpleAtoi(parts[0], &spec.frame) ||
        !absl::SimpleAtod(parts[1], &spec.cm) || !std::isfinite(spec.cm) || spec.frame < 0 ||
        spec.cm < 0) {
      return refuse();
    }
    moved = true;
  }
  return spec;
}

double JointNoiseDeg(const PerturbSpec& spec, int test, int run, int frame, int joint) {
  if (spec.joint_noise_deg == 0 || frame <= 0) return 0;
  const CounterRng rng(Mix64(static_cast<uint64_t>(test)) ^ static_cast<uint64_t>(run),
                       /*stream=*/0x6a6f696e74);
  const uint64_t i = 2 * (static_cast<uint64_t>(frame) * sim::kJoints + joint);
  return spec.joint_noise_deg * std::sqrt(-2 * std::log(rng.Uniform(i))) *
         std::cos(2 * M_PI * rng.Uniform(i + 1));
}

void AddJointNoise(const PerturbSpec& spec, int test, int run, int first_frame,
                   client::Trajectory* commands) {
  if (spec.joint_noise_deg == 0) return;
  for (int r = 0; r < commands->steps; ++r) {
    for (int j = 0; j < sim::kJoints; ++j) {
      commands->values[static_cast<size_t>(r) * commands->dims() + j] +=
          JointNoiseDeg(spec, test, run, first_frame + r, j);
    }
  }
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
