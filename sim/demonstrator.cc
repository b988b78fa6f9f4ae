#include "sim/demonstrator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/counter_rng.h"
#include "base/status_macros.h"
#include "sim/ik.h"

namespace glean::sim {
namespace {

// One straight segment of the gripper centre (m) between two waypoints, with its gripper command.
enum Waypoint { kHome, kAboveBlock, kAtBlock, kLifted, kAboveDisc, kAtDisc, kWaypoints };
struct Segment {
  Waypoint from, to;
  double duration_s;
  double gripper;
};

double MinimumJerk(double tau) { return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau); }

Eigen::Matrix3d PointingDown() {
  Eigen::Matrix3d r;
  r << -1, 0, 0, 0, 1, 0, 0, 0, -1;
  return r;
}

// Where the gripper centre goes: over the block (at `block_xy_m`, where the grasp aims), down to
// it, lifted, over the disc at `disc_xy_m` (where the gripper must be for the block to land on
// the disc) and down.
using Waypoints = std::array<Eigen::Vector3d, kWaypoints>;
Waypoints MakeWaypoints(const ArmModel& arm, const DemoOptions& options,
                        const Eigen::Vector2d& block_xy_m, const Eigen::Vector2d& lift_xy_m,
                        const Eigen::Vector2d& disc_xy_m) {
  const double block_z_m = (Table().top_z_cm + kBlockSizeCm / 2) / 100;
  const double lifted_z_m = block_z_m + options.carry_height_cm / 100;
  Waypoints w;
  w[kHome] = arm.GripperPose(DegToRad(arm.home_deg())).position_m;
  w[kAboveBlock] = {block_xy_m.x(), block_xy_m.y(), block_z_m + options.approach_height_cm / 100};
  w[kAtBlock] = {block_xy_m.x(), block_xy_m.y(), block_z_m};
  w[kLifted] = {lift_xy_m.x(), lift_xy_m.y(), lifted_z_m};
  w[kAboveDisc] = {disc_xy_m.x(), disc_xy_m.y(), lifted_z_m};
  w[kAtDisc] = {disc_xy_m.x(), disc_xy_m.y(), block_z_m + options.place_clearance_cm / 100};
  return w;
}

// The path from home over the block, down, closed, lifted, over the disc and down (and open,
// with open_at_disc), its segments' durations fitted with the tail into the frames. Sets
// *total_s to the path's duration.
std::vector<Segment> GraspAndPlacePath(const Waypoints& w, const DemoOptions& options,
                                       double* total_s) {
  const EpisodeOptions& eo = options.episode;
  auto horizontal_s = [&](Waypoint p, Waypoint q) {
    return std::max(options.min_move_s, (w[q] - w[p]).norm() / options.speed_m_s);
  };
  std::vector<Segment> path = {
      {kHome, kAboveBlock, horizontal_s(kHome, kAboveBlock), 100},
      {kAboveBlock, kAtBlock, options.vertical_s, 100},
      {kAtBlock, kAtBlock, options.close_s, 0},
      {kAtBlock, kLifted, options.vertical_s, 0},
      {kLifted, kAboveDisc, horizontal_s(kLifted, kAboveDisc), 0},
      {kAboveDisc, kAtDisc, options.vertical_s, 0},
  };
  if (options.open_at_disc) path.push_back({kAtDisc, kAtDisc, options.open_s, 100});
  // Fit the movement and its tail into the frames, leaving a few for padding.
  *total_s = 0;
  for (const Segment& s : path) *total_s += s.duration_s;
  const double room_s = (eo.frames - 4) * eo.frame_duration_s - options.tail_s;
  if (*total_s > room_s) {
    for (Segment& s : path) s.duration_s *= room_s / *total_s;
    *total_s = room_s;
  }
  return path;
}

// The joint noise of a demonstration: per frame k a Gaussian draw per joint (none at frame 0),
// linear in between, as a plan's commands are interpolated.
class JointNoise {
 public:
  JointNoise(const DemoVariation& v, double frame_duration_s)
      : rng_(v.seed, /*stream=*/7),
        sd_rad_(v.joint_noise_deg / kDegPerRad),
        frame_s_(frame_duration_s) {}

  JointVector At(double t_s) const {
    if (sd_rad_ == 0) return JointVector::Zero();
    const double f = t_s / frame_s_;
    const int k = static_cast<int>(std::floor(f));
    const double a = f - k;
    return (1 - a) * Draw(k) + a * Draw(k + 1);
  }

 private:
  JointVector Draw(int frame) const {
    JointVector out = JointVector::Zero();
    if (frame <= 0) return out;
    for (int j = 0; j < kJoints; ++j) {
      // Box-Muller on two counter-based uniforms: the same draws wherever it runs.
      const uint64_t i = 2 * (static_cast<uint64_t>(frame) * kJoints + j);
      out[j] = sd_rad_ * std::sqrt(-2 * std::log(rng_.Uniform(i))) *
               std::cos(2 * M_PI * rng_.Uniform(i + 1));
    }
    return out;
  }

  CounterRng rng_;
  double sd_rad_;
  double frame_s_;
};

// What the demonstrator knows of the world at a knot, with a variation: the task block where it
// is, and once it is held, where it sits against the gripper.
struct Watch {
  Eigen::Vector2d block_xy_m;
  Eigen::Vector2d lift_xy_m;
  Eigen::Vector2d disc_xy_m;
};

// The path's point at knot time t along segment `k`, re-solved when its waypoint moved: from the
// point the path had reached, to the new waypoint, over the segment's remaining time.
class PathFollower {
 public:
  PathFollower(std::vector<Segment> path, const Waypoints& w) : path_(std::move(path)), w_(w) {
    from_ = w_[path_[0].from];
    to_ = w_[path_[0].to];
  }

  // The segment of the last point (0: the move over the block, 1: the descent, 2: the close).
  size_t segment() const { return k_; }
  const std::vector<Segment>& path() const { return path_; }

  // The point at path time t (ascending over calls); `w` the waypoints as now known.
  Eigen::Vector3d At(double t, const Waypoints& w, double* gripper) {
    size_t k = 0;
    while (k + 1 < path_.size() && t > path_[k].duration_s) t -= path_[k++].duration_s;
    const Segment& s = path_[k];
    if (k != k_) {  // entering a segment: it starts where the last one was to end
      from_ = to_;
      to_ = w[s.to];
      k_ = k;
      last_a_ = 0;
    }
    const double a = MinimumJerk(std::clamp(t / s.duration_s, 0.0, 1.0));
    if (w[s.to] != to_ && a < 1) {
      const Eigen::Vector3d here = from_ + last_a_ * (to_ - from_);
      to_ = w[s.to];
      from_ = (here - last_a_ * to_) / (1 - last_a_);
    }
    last_a_ = a;
    *gripper = s.gripper;
    return from_ + a * (to_ - from_);
  }

 private:
  std::vector<Segment> path_;
  Waypoints w_;
  size_t k_ = 0;
  Eigen::Vector3d from_, to_;
  double last_a_ = 0;
};

absl::Status IkFailure(const Pose& target, const IkResult& r) {
  return absl::FailedPreconditionError(absl::StrFormat(
      "the gripper cannot reach (%.1f, %.1f, %.1f) cm pointing down (IK error %.2f mm, %.3f rad)",
      100 * target.position_m.x(), 100 * target.position_m.y(), 100 * target.position_m.z(),
      1000 * r.position_error_m, r.orientation_error_rad));
}

}  // namespace

absl::StatusOr<Demonstration> Demonstrate(const ArmModel& arm, const Scene& scene,
                                          const DemoOptions& options) {
  GLEAN_RETURN_IF_ERROR(ValidateScene(scene));
  GLEAN_RETURN_IF_ERROR(ValidateEpisodeOptions(options.episode));
  if (!scene.task.given()) {
    return absl::InvalidArgumentError("scene.task: a demonstration needs a task (block and disc)");
  }
  const EpisodeOptions& eo = options.episode;
  const DemoVariation& v = options.variation;
  const int task_block = scene.task.block;
  Watch watch;
  watch.block_xy_m =
      scene.block_xy_cm[task_block] / 100 + Eigen::Vector2d(v.grasp_offset_cm / 100, 0);
  watch.lift_xy_m = watch.block_xy_m;
  watch.disc_xy_m = scene.disc_xy_cm[scene.task.disc] / 100;
  auto waypoints = [&] {
    return MakeWaypoints(arm, options, watch.block_xy_m, watch.lift_xy_m, watch.disc_xy_m);
  };
  double total_s = 0;
  PathFollower follower(GraspAndPlacePath(waypoints(), options, &total_s), waypoints());
  const int knots = static_cast<int>(std::ceil(total_s / options.ik_step_s)) + 1;
  IkOptions ik;
  ik.rest_rad = DegToRad(arm.home_deg());
  Pose target;
  target.rotation = PointingDown();
  const JointNoise noise(v, eo.frame_duration_s);
  // The noise fades out over the descent at the disc: a demonstration always ends with its
  // recovery complete and the block placed as aimed.
  double place_from_s = 0, place_s = 1;
  for (const Segment& segment : follower.path()) {
    if (segment.to == kAtDisc) {
      place_s = segment.duration_s;
      break;
    }
    place_from_s += segment.duration_s;
  }
  auto noise_scale = [&](double t) {
    return std::clamp(1 - (t - place_from_s) / place_s, 0.0, 1.0);
  };

  GLEAN_ASSIGN_OR_RETURN(std::unique_ptr<Simulation> sim,
                         Simulation::Create(arm, scene, eo.physics_dt_s, eo.contact_rule));
  // Knot i's command, solved when the arm reaches knot i - 1 from the world as it then is.
  JointVector clean = ik.rest_rad;  // the last knot's joints before the noise: the IK's guess
  double gripper = 100;
  auto solve_knot = [&](int i, JointVector* q) -> absl::Status {
    const double t = std::min(i * options.ik_step_s, total_s);
    if (v.any()) {
      const Frame f = sim->Observe();
      if (sim->held_block() == task_block) {
        // The carry aims the held block, not the gripper, at the disc.
        const Eigen::Vector2d held =
            (f.segment<2>(BlockXyzDim(task_block)) - f.segment<2>(kGripperXyzDim)) / 100;
        watch.disc_xy_m = scene.disc_xy_cm[scene.task.disc] / 100 - held;
      } else if (sim->grasps().empty() && follower.segment() < 2) {
        // Until the gripper closes: once it does, the fingers push the block, and following
        // that push would chase it.
        watch.block_xy_m = f.segment<2>(BlockXyzDim(task_block)) / 100 +
                           Eigen::Vector2d(v.grasp_offset_cm / 100, 0);
        watch.lift_xy_m = watch.block_xy_m;
      }
    }
    target.position_m = follower.At(t, waypoints(), &gripper);
    const IkResult r = SolveIk(arm, target, clean, ik);
    if (r.position_error_m > 5e-4 || r.orientation_error_rad > 5e-3) return IkFailure(target, r);
    clean = r.q_rad;
    *q = v.joint_noise_deg == 0 ? clean : arm.ClampToLimits(clean + noise_scale(t) * noise.At(t));
    return absl::OkStatus();
  };

  // Execute and record once per frame.
  const int steps_per_knot = static_cast<int>(std::lround(options.ik_step_s / eo.physics_dt_s));
  const int steps_per_frame = static_cast<int>(std::lround(eo.frame_duration_s / eo.physics_dt_s));
  const int64_t move_steps = static_cast<int64_t>(knots - 1) * steps_per_knot;
  const int64_t record_steps =
      move_steps + static_cast<int64_t>(std::lround(options.tail_s / eo.physics_dt_s));
  Demonstration demo;
  demo.frames.resize(eo.frames, kFrameDims);
  demo.frames.row(0) = sim->Observe().transpose();
  int recorded = 1;
  JointVector q0, q1;
  GLEAN_RETURN_IF_ERROR(solve_knot(0, &q0));
  GLEAN_RETURN_IF_ERROR(solve_knot(1, &q1));
  int knot = 0;  // the interval q0 -> q1 is knot..knot+1
  ArmCommand cmd;
  for (int64_t step = 1; step <= record_steps && recorded < eo.frames; ++step) {
    const int64_t i = std::min<int64_t>((step - 1) / steps_per_knot, knots - 2);
    if (i != knot) {
      q0 = q1;
      GLEAN_RETURN_IF_ERROR(solve_knot(static_cast<int>(i) + 1, &q1));
      knot = static_cast<int>(i);
    }
    const double a = std::min(1.0, static_cast<double>(step - i * steps_per_knot) / steps_per_knot);
    cmd.q_rad = q0 + a * (q1 - q0);
    if (step <= move_steps) {
      cmd.qd_rad_s = (q1 - q0) / options.ik_step_s;
    } else {
      cmd.q_rad = q1;
      cmd.qd_rad_s.setZero();
    }
    cmd.gripper = gripper;
    sim->Step(cmd);
    if (step % steps_per_frame == 0) {
      if (v.move_dy_cm != 0 && recorded == v.move_frame) {
        std::string why;
        demo.move_applied = sim->MoveBlock(task_block, {0, v.move_dy_cm / 100}, &why);
      }
      demo.frames.row(recorded++) = sim->Observe().transpose();
    }
  }
  demo.last_moving_frame = recorded - 1;
  for (int k = recorded; k < eo.frames; ++k) demo.frames.row(k) = demo.frames.row(recorded - 1);
  if (!sim->grasps().empty()) {
    demo.grasp_frame = static_cast<int>(sim->grasps().front().time_s / eo.frame_duration_s);
  }
  demo.report = FinishEpisode(scene, q1, eo, FrameMatrix(), sim.get());
  return demo;
}

}  // namespace glean::sim
