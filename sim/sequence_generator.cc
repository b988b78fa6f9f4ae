#include "sim/sequence_generator.h"

#include <algorithm>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/counter_rng.h"
#include "base/status_macros.h"
#include "sim/episode.h"

namespace glean::sim {

EpisodeOptions ReplayOptions(const DemoOptions& demo, const Scene& scene, bool move_applied) {
  EpisodeOptions o = demo.episode;
  if (move_applied) {
    o.perturbations.push_back(
        Perturbation{demo.variation.move_frame, scene.task.block, 0, demo.variation.move_dy_cm});
  }
  return o;
}

absl::Status ValidateDemoVariationRanges(const DemoVariationRanges& r, int frames) {
  auto bad = [](const char* flag, double value, const std::string& need) {
    return absl::InvalidArgumentError(absl::StrCat("--", flag, " = ", value, "; need ", need));
  };
  if (!(r.joint_noise_deg >= 0 && r.joint_noise_deg <= 5)) {
    return bad("demo_joint_noise_deg", r.joint_noise_deg, "0..5");
  }
  if (!(r.grasp_offset_cm >= 0 && r.grasp_offset_cm <= 3)) {
    return bad("demo_grasp_offset_cm", r.grasp_offset_cm, "0..3");
  }
  if (!(r.move_fraction >= 0 && r.move_fraction <= 1)) {
    return bad("demo_move_fraction", r.move_fraction, "0..1");
  }
  if (!(r.move_cm >= 0 && r.move_cm <= kMaxPerturbationCm)) {
    return bad("demo_move_cm", r.move_cm, absl::StrCat("0..", kMaxPerturbationCm));
  }
  if (r.move_fraction > 0 && r.move_cm == 0) {
    return bad("demo_move_cm", r.move_cm, "> 0 with --demo_move_fraction > 0");
  }
  if (r.move_first_frame < 1 || r.move_last_frame < r.move_first_frame ||
      r.move_last_frame > frames - 1) {
    return absl::InvalidArgumentError(absl::StrCat("--demo_move_frames = ", r.move_first_frame, "-",
                                                   r.move_last_frame, "; need 1..", frames - 1,
                                                   ", first <= last"));
  }
  return absl::OkStatus();
}

namespace {

// +1 or -1: the y direction that takes the task block away from the other one, reversed where a
// move of `cm` that way would put its footprint off the table.
double AwayFromOtherBlock(const Scene& scene, double cm) {
  const Eigen::Vector2d& task = scene.block_xy_cm[scene.task.block];
  const Eigen::Vector2d& other = scene.block_xy_cm[1 - scene.task.block];
  double sign = task.y() >= other.y() ? 1 : -1;
  const double y = task.y() + sign * cm;
  if (y - kBlockSizeCm / 2 < Table().y_min_cm || y + kBlockSizeCm / 2 > Table().y_max_cm) {
    sign = -sign;
  }
  return sign;
}

}  // namespace

DemoVariation DrawDemoVariation(const DemoVariationRanges& r, uint64_t scene_seed,
                                const Scene& scene) {
  DemoVariation v;
  if (!r.any()) return v;
  const CounterRng rng(scene_seed, /*stream=*/11);
  v.seed = rng.Bits(0);
  v.joint_noise_deg = r.joint_noise_deg * rng.Uniform(1);
  v.grasp_offset_cm = r.grasp_offset_cm * (2 * rng.Uniform(2) - 1);
  if (rng.Uniform(3) <= r.move_fraction) {
    const double size = r.move_cm * (1 + 2 * rng.Uniform(4)) / 3;
    const bool away = r.move_away && scene.task.given();
    v.move_dy_cm = size * (away ? AwayFromOtherBlock(scene, size) : rng.Uniform(5) <= 0.5 ? 1 : -1);
    const int span = r.move_last_frame - r.move_first_frame + 1;
    v.move_frame = r.move_first_frame + std::min(span - 1, static_cast<int>(rng.Uniform(6) * span));
  }
  return v;
}

absl::StatusOr<GeneratedSequence> GenerateSequence(const ArmModel& arm, uint64_t seed, int split,
                                                   int index, const SceneSpread& spread,
                                                   const DemoOptions& demo, int* rejected,
                                                   const DemoVariationRanges& variation) {
  const Task task = TaskByIndex(index);
  for (int attempt = 0; attempt < 20; ++attempt) {
    const uint64_t scene_seed =
        Mix64(Mix64(Mix64(seed) ^ static_cast<uint64_t>(split)) ^ Mix64(index * 64 + attempt));
    GLEAN_ASSIGN_OR_RETURN(Scene scene, SampleScene(arm, scene_seed, task, spread));
    DemoOptions options = demo;
    options.variation = DrawDemoVariation(variation, scene_seed, scene);
    absl::StatusOr<Demonstration> d = Demonstrate(arm, scene, options);
    if (!d.ok() && d.status().code() != absl::StatusCode::kFailedPrecondition) return d.status();
    if (!d.ok() || !d->report.success) {
      ++*rejected;
      continue;
    }
    if (options.variation.any()) {
      // A demonstration that recovers must also replay: its frames, executed as a plan in its
      // scene with the same block move, succeed.
      absl::StatusOr<EpisodeReport> replay =
          ExecutePlan(arm, scene, d->frames, ReplayOptions(options, scene, d->move_applied));
      if (!replay.ok()) return replay.status();
      if (!replay->success) {
        ++*rejected;
        continue;
      }
    }
    GeneratedSequence g;
    g.sequence.scene = scene;
    g.sequence.scene_seed = scene_seed;
    g.sequence.grasp_frame = d->grasp_frame;
    g.sequence.last_moving_frame = d->last_moving_frame;
    g.sequence.frames = std::move(d->frames);
    g.sequence.variation = options.variation;
    g.sequence.move_applied = d->move_applied;
    if (!d->report.grasps.empty()) g.sequence.grasp_offset_cm = d->report.grasps[0].offset_cm;
    g.report = std::move(d->report);
    return g;
  }
  return absl::InternalError(
      absl::StrCat("split ", split, " sequence ", index, ": 20 scenes in a row failed"));
}

}  // namespace glean::sim
