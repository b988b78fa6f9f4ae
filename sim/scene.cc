#include "sim/scene.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/counter_rng.h"
#include "base/status_macros.h"

namespace glean::sim {
namespace {

absl::Status Bad(const std::string& field, double value, absl::string_view why) {
  return absl::InvalidArgumentError(absl::StrCat(field, " = ", value, ": ", why));
}

}  // namespace

double BlockGapCm(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = (a - b).cwiseAbs();
  return std::max(d.x(), d.y()) - kBlockSizeCm;
}

const TableSpec& Table() {
  static const TableSpec table;
  return table;
}

Eigen::Vector2d WorkspaceCentreCm(const ArmModel& arm) {
  return 100.0 * arm.GripperPose(DegToRad(arm.home_deg())).position_m.head<2>();
}

bool FootprintOverlapsDisc(const Eigen::Vector2d& block_xy_cm, double block_yaw_rad,
                           const Eigen::Vector2d& disc_xy_cm, double gap_cm) {
  const Eigen::Vector2d d = disc_xy_cm - block_xy_cm;
  const double c = std::cos(block_yaw_rad), s = std::sin(block_yaw_rad);
  const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  const double h = kBlockSizeCm / 2 + gap_cm / 2;
  const Eigen::Vector2d nearest(std::clamp(local.x(), -h, h), std::clamp(local.y(), -h, h));
  return (local - nearest).norm() < kDiscDiameterCm / 2 + gap_cm / 2;
}

absl::Status ValidateScene(const Scene& scene) {
  const TableSpec& t = Table();
  auto check_xy = [&](const std::string& name, const Eigen::Vector2d& xy,
                      double half_cm) -> absl::Status {
    const double lo[2] = {t.x_min_cm, t.y_min_cm}, hi[2] = {t.x_max_cm, t.y_max_cm};
    for (int k = 0; k < 2; ++k) {
      const std::string field = absl::StrCat(name, k == 0 ? ".x_cm" : ".y_cm");
      if (!std::isfinite(xy[k])) return Bad(field, xy[k], "not a finite number");
      if (xy[k] - half_cm < lo[k] || xy[k] + half_cm > hi[k]) {
        return Bad(field, xy[k],
                   absl::StrCat("off the table (", k == 0 ? "x" : "y", " in [", lo[k] + half_cm,
                                ", ", hi[k] - half_cm, "] keeps it on)"));
      }
    }
    return absl::OkStatus();
  };
  for (int b = 0; b < kBlocks; ++b) {
    absl::Status s =
        check_xy(absl::StrCat("scene.block[", b, "]"), scene.block_xy_cm[b], kBlockSizeCm / 2);
    if (!s.ok()) return s;
  }
  for (int d = 0; d < kDiscs; ++d) {
    absl::Status s =
        check_xy(absl::StrCat("scene.disc[", d, "]"), scene.disc_xy_cm[d], kDiscDiameterCm / 2);
    if (!s.ok()) return s;
  }
  if (BlockGapCm(scene.block_xy_cm[0], scene.block_xy_cm[1]) < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("scene.block[1] = (", scene.block_xy_cm[1].x(), ", ", scene.block_xy_cm[1].y(),
                     ") cm overlaps scene.block[0] = (", scene.block_xy_cm[0].x(), ", ",
                     scene.block_xy_cm[0].y(), ") cm"));
  }
  if ((scene.disc_xy_cm[0] - scene.disc_xy_cm[1]).norm() < kDiscDiameterCm) {
    return absl::InvalidArgumentError(
        absl::StrCat("scene.disc[1] = (", scene.disc_xy_cm[1].x(), ", ", scene.disc_xy_cm[1].y(),
                     ") cm overlaps scene.disc[0] = (", scene.disc_xy_cm[0].x(), ", ",
                     scene.disc_xy_cm[0].y(), ") cm"));
  }
  for (int b = 0; b < kBlocks; ++b) {
    for (int d = 0; d < kDiscs; ++d) {
      if (FootprintOverlapsDisc(scene.block_xy_cm[b], 0, scene.disc_xy_cm[d])) {
        return absl::InvalidArgumentError(
            absl::StrCat("scene.block[", b, "] = (", scene.block_xy_cm[b].x(), ", ",
                         scene.block_xy_cm[b].y(), ") cm overlaps scene.disc[", d, "] = (",
                         scene.disc_xy_cm[d].x(), ", ", scene.disc_xy_cm[d].y(), ") cm"));
      }
    }
  }
  if (scene.task.block < -1 || scene.task.block >= kBlocks) {
    return Bad("scene.task.block", scene.task.block, "no such block (0, 1 or -1 for none)");
  }
  if (scene.task.disc < -1 || scene.task.disc >= kDiscs) {
    return Bad("scene.task.disc", scene.task.disc, "no such disc (0, 1 or -1 for none)");
  }
  if ((scene.task.block < 0) != (scene.task.disc < 0)) {
    return Bad("scene.task.disc", scene.task.disc, "a task gives both a block and a disc");
  }
  return absl::OkStatus();
}

absl::Status ValidateSceneSpread(const SceneSpread& spread) {
  const std::pair<const char*, double> fields[] = {{"spread.block_x_cm", spread.block_x_cm},
                                                   {"spread.block_y_cm", spread.block_y_cm},
                                                   {"spread.disc_cm", spread.disc_cm}};
  for (const auto& [name, value] : fields) {
    if (!(value >= 0 && value <= 10)) return Bad(name, value, "must lie in [0, 10] cm");
  }
  return absl::OkStatus();
}

absl::StatusOr<Scene> SampleScene(const ArmModel& arm, uint64_t seed, Task task,
                                  const SceneSpread& spread, double min_gap_cm) {
  GLEAN_RETURN_IF_ERROR(ValidateSceneSpread(spread));
  const CounterRng rng(seed, /*stream=*/0x5ce9e);
  uint64_t index = 0;
  // A standard normal truncated at 2.5 sigma (Box-Muller, redrawn beyond the cut).
  auto normal = [&]() {
    for (int tries = 0; tries < 64; ++tries) {
      const double u1 = rng.Uniform(index++), u2 = rng.Uniform(index++);
      const double n = std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
      if (std::abs(n) <= 2.5) return n;
    }
    return 0.0;
  };
  const Eigen::Vector2d c = WorkspaceCentreCm(arm);
  for (int attempt = 0; attempt < 100; ++attempt) {
    Scene s;
    s.task = task;
    s.block_xy_cm[0] = c + Eigen::Vector2d(kBlockOffsetCm, 0);
    s.block_xy_cm[1] = c + Eigen::Vector2d(-kBlockOffsetCm, 0);
    s.disc_xy_cm[0] = c + Eigen::Vector2d(0, kDiscOffsetCm);
    s.disc_xy_cm[1] = c + Eigen::Vector2d(0, -kDiscOffsetCm);
    for (Eigen::Vector2d& p : s.block_xy_cm) {
      p.x() += spread.block_x_cm * normal();
      p.y() += spread.block_y_cm * normal();
    }
    for (Eigen::Vector2d& p : s.disc_xy_cm) {
      p.x() += spread.disc_cm * normal();
      p.y() += spread.disc_cm * normal();
    }
    if (!ValidateScene(s).ok()) continue;
    bool clear = BlockGapCm(s.block_xy_cm[0], s.block_xy_cm[1]) >= min_gap_cm &&
                 (s.disc_xy_cm[0] - s.disc_xy_cm[1]).norm() >= kDiscDiameterCm + min_gap_cm;
    for (int b = 0; b < kBlocks; ++b) {
      for (int d = 0; d < kDiscs; ++d) {
        clear = clear && !FootprintOverlapsDisc(s.block_xy_cm[b], 0, s.disc_xy_cm[d], min_gap_cm);
      }
    }
    if (clear) return s;
  }
  return absl::InternalError(absl::StrCat("no valid scene in 100 draws from seed ", seed));
}

}  // namespace glean::sim
