#include "sim/report.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace glean::sim {
namespace {

constexpr double kMaxTiltDeg = 20;
constexpr double kDropHeightCm = 1.5;
constexpr double kDisturbedCm = 1.5;

int FrameOf(double time_s, double frame_duration_s, int plan_frames) {
  const int f = static_cast<int>(std::floor(time_s / frame_duration_s + 1e-9));
  return std::min(f, plan_frames);
}

}  // namespace

const char* FailureName(FailureKind kind) {
  switch (kind) {
    case FailureKind::kHitTable:
      return "hit_table";
    case FailureKind::kHitBlock:
      return "hit_block";
    case FailureKind::kKnockedOver:
      return "knocked_over";
    case FailureKind::kDropped:
      return "dropped";
    case FailureKind::kOffTable:
      return "off_table";
    case FailureKind::kDisturbed:
      return "disturbed";
    case FailureKind::kNoGrasp:
      return "no_grasp";
    case FailureKind::kWrongBlock:
      return "wrong_block";
    case FailureKind::kUnstable:
      return "unstable";
  }
  return "unknown";
}

namespace {

// The grasps and releases as frames; a block released too high above the table is dropped.
// Returns which blocks were grasped.
std::array<bool, kBlocks> RecordGraspsAndReleases(const Simulation& sim, double frame_duration_s,
                                                  int plan_frames, EpisodeReport* r) {
  std::array<bool, kBlocks> grasped{};
  for (const GraspEvent& g : sim.grasps()) {
    r->grasps.push_back(
        GraspRecord{FrameOf(g.time_s, frame_duration_s, plan_frames), g.block, g.offset_cm});
    grasped[g.block] = true;
  }
  for (const ReleaseEvent& e : sim.releases()) {
    const int frame = FrameOf(e.time_s, frame_duration_s, plan_frames);
    r->releases.push_back(ReleaseRecord{frame, e.block, e.height_above_table_cm});
    if (e.height_above_table_cm > kDropHeightCm) {
      r->failures.push_back(
          Failure{FailureKind::kDropped, frame, e.block,
                  absl::StrFormat("block %d released %.1f cm above the table%s", e.block,
                                  e.height_above_table_cm,
                                  frame >= plan_frames ? " at the end of the plan" : "")});
    }
  }
  return grasped;
}

// The arm driven into the table or down onto a block, and the first restored block state.
void RecordStallsAndInstability(const Simulation& sim, double frame_duration_s, int plan_frames,
                                EpisodeReport* r) {
  if (sim.first_table_stall_s() >= 0) {
    const int frame = FrameOf(sim.first_table_stall_s(), frame_duration_s, plan_frames);
    r->failures.push_back(
        Failure{FailureKind::kHitTable, frame, -1,
                absl::StrFormat(
                    "the arm was driven into the table from frame %d (%d ms of stall)", frame,
                    static_cast<int>(std::lround(sim.table_stall_steps() * sim.dt_s() * 1000)))});
  }
  for (int b = 0; b < kBlocks; ++b) {
    if (sim.first_block_stall_s(b) < 0) continue;
    const int frame = FrameOf(sim.first_block_stall_s(b), frame_duration_s, plan_frames);
    r->failures.push_back(Failure{
        FailureKind::kHitBlock, frame, b,
        absl::StrFormat(
            "the arm was driven down onto block %d from frame %d (%d ms of stall)", b, frame,
            static_cast<int>(std::lround(sim.block_stall_steps(b) * sim.dt_s() * 1000)))});
  }
  for (const auto& [time_s, b] : sim.unstable_events()) {
    bool seen = false;
    for (const Failure& f : r->failures) seen = seen || (f.kind == FailureKind::kUnstable);
    if (seen) continue;
    const int frame = FrameOf(time_s, frame_duration_s, plan_frames);
    r->failures.push_back(Failure{FailureKind::kUnstable, frame, b,
                                  absl::StrFormat("block %d's state was restored", b)});
  }
}

// Where block b ended: position, tilt, yaw, the nearest disc and whether it lies on it; a block
// knocked over, off the table or pushed without a grasp is a failure.
void ScoreBlock(const Scene& scene, const Simulation& sim, int b, bool grasped, EpisodeReport* r) {
  const TableSpec& t = Table();
  const BlockState s = sim.block(b);
  BlockOutcome& o = r->blocks[b];
  o.position_cm = 100 * s.position_m;
  double up = 0;
  int up_axis = 2;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(s.rotation(2, k)) > up) up = std::abs(s.rotation(2, k)), up_axis = k;
  }
  o.tilt_deg = std::acos(std::min(1.0, up)) * kDegPerRad;
  // Yaw of a side axis (one of the two axes that is not up), folded into (-45, 45].
  const int side = up_axis == 0 ? 1 : 0;
  double yaw = std::atan2(s.rotation(1, side), s.rotation(0, side)) * kDegPerRad;
  yaw = std::fmod(yaw + 45.0, 90.0);
  if (yaw <= 0) yaw += 90;
  o.yaw_deg = yaw - 45;
  const double rest_z_cm = t.top_z_cm + kBlockSizeCm / 2;
  o.upright_on_table = o.tilt_deg < kMaxTiltDeg && std::abs(o.position_cm.z() - rest_z_cm) < 1.0;
  double best = 1e300;
  for (int d = 0; d < kDiscs; ++d) {
    const double e = (o.position_cm.head<2>() - scene.disc_xy_cm[d]).norm();
    if (e < best) best = e, o.nearest_disc = d;
  }
  o.placement_error_cm = best;
  o.on_disc =
      o.upright_on_table && FootprintOverlapsDisc(o.position_cm.head<2>(), o.yaw_deg / kDegPerRad,
                                                  scene.disc_xy_cm[o.nearest_disc]);
  if (o.tilt_deg >= kMaxTiltDeg) {
    r->failures.push_back(
        Failure{FailureKind::kKnockedOver, -1, b,
                absl::StrFormat("block %d ended tilted %.0f deg", b, o.tilt_deg)});
  }
  if (o.position_cm.z() < t.top_z_cm - 1) {
    r->failures.push_back(
        Failure{FailureKind::kOffTable, -1, b, absl::StrFormat("block %d fell off the table", b)});
  }
  const double moved_cm = (o.position_cm.head<2>() - scene.block_xy_cm[b]).norm();
  if (!grasped && moved_cm > kDisturbedCm) {
    r->failures.push_back(
        Failure{FailureKind::kDisturbed, -1, b,
                absl::StrFormat("block %d was pushed %.1f cm without being grasped", b, moved_cm)});
  }
}

}  // namespace

EpisodeReport ScoreEpisode(const Scene& scene, const Simulation& sim, double frame_duration_s,
                           int plan_frames) {
  EpisodeReport r;
  r.task = scene.task;
  r.simulated_time_s = static_cast<double>(sim.steps()) * sim.dt_s();
  r.physics_steps = sim.steps();
  r.solver_messages = sim.solver_messages();
  const std::array<bool, kBlocks> grasped =
      RecordGraspsAndReleases(sim, frame_duration_s, plan_frames, &r);
  RecordStallsAndInstability(sim, frame_duration_s, plan_frames, &r);
  if (sim.grasps().empty()) {
    r.failures.push_back(Failure{FailureKind::kNoGrasp, -1, -1, "no block was grasped"});
  } else if (scene.task.given() && !grasped[scene.task.block]) {
    r.failures.push_back(Failure{FailureKind::kWrongBlock, -1, 1 - scene.task.block,
                                 absl::StrFormat("block %d was grasped, the task's block is %d",
                                                 1 - scene.task.block, scene.task.block)});
  }
  for (int b = 0; b < kBlocks; ++b) ScoreBlock(scene, sim, b, grasped[b], &r);

  const bool unstable = !sim.unstable_events().empty();
  if (scene.task.given()) {
    const BlockOutcome& o = r.blocks[scene.task.block];
    r.placement_error_cm = (o.position_cm.head<2>() - scene.disc_xy_cm[scene.task.disc]).norm();
    r.success = !unstable && o.upright_on_table &&
                FootprintOverlapsDisc(o.position_cm.head<2>(), o.yaw_deg / kDegPerRad,
                                      scene.disc_xy_cm[scene.task.disc]);
  } else {
    r.placement_error_cm = std::min(r.blocks[0].placement_error_cm, r.blocks[1].placement_error_cm);
    r.success = !unstable && (r.blocks[0].on_disc || r.blocks[1].on_disc);
  }
  return r;
}

std::string ReportToText(const EpisodeReport& r) {
  std::string s = absl::StrFormat(
      "task block %d disc %d\nsuccess %d\nplacement_error_cm %.17g\nsimulated_time_s %.17g\n"
      "physics_steps %d\nsolver_messages %d\n",
      r.task.block, r.task.disc, r.success ? 1 : 0, r.placement_error_cm, r.simulated_time_s,
      r.physics_steps, r.solver_messages);
  for (int b = 0; b < kBlocks; ++b) {
    const BlockOutcome& o = r.blocks[b];
    absl::StrAppendFormat(&s,
                          "block %d position_cm %.17g %.17g %.17g tilt_deg %.17g yaw_deg %.17g "
                          "nearest_disc %d placement_error_cm %.17g on_disc %d upright %d\n",
                          b, o.position_cm.x(), o.position_cm.y(), o.position_cm.z(), o.tilt_deg,
                          o.yaw_deg, o.nearest_disc, o.placement_error_cm, o.on_disc ? 1 : 0,
                          o.upright_on_table ? 1 : 0);
  }
  for (const GraspRecord& g : r.grasps) {
    absl::StrAppendFormat(&s, "grasp frame %d block %d offset_cm %.17g %.17g %.17g\n", g.frame,
                          g.block, g.offset_cm.x(), g.offset_cm.y(), g.offset_cm.z());
  }
  for (const ReleaseRecord& e : r.releases) {
    absl::StrAppendFormat(&s, "release frame %d block %d height_cm %.17g\n", e.frame, e.block,
                          e.height_above_table_cm);
  }
  for (const Failure& f : r.failures) {
    absl::StrAppendFormat(&s, "failure %s frame %d block %d: %s\n", FailureName(f.kind), f.frame,
                          f.block, f.description);
  }
  for (const PerturbationRecord& p : r.perturbations) {
    absl::StrAppendFormat(&s, "perturbation frame %d block %d offset_cm %.17g %.17g applied %d%s\n",
                          p.frame, p.block, p.dx_cm, p.dy_cm, p.applied ? 1 : 0,
                          p.applied ? "" : absl::StrCat(": ", p.not_applied_because));
  }
  for (Eigen::Index k = 0; k < r.frames.rows(); ++k) {
    absl::StrAppend(&s, "frame ", k);
    for (Eigen::Index j = 0; j < r.frames.cols(); ++j) {
      absl::StrAppendFormat(&s, " %.17g", r.frames(k, j));
    }
    s += "\n";
  }
  return s;
}

}  // namespace glean::sim
