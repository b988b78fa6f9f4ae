#include "sim/demonstrator.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/status_macros.h"
#include "sim/ik.h"

namespace glean::sim {
namespace {

// One straight segment of the gripper centre (m) with its gripper command.
struct Segment {
  Eigen::Vector3d from_m, to_m;
  double duration_s;
  double gripper;
};

double MinimumJerk(double tau) { return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau); }

Eigen::Matrix3d PointingDown() {
  Eigen::Matrix3d r;
  r << -1, 0, 0, 0, 1, 0, 0, 0, -1;
  return r;
}

// The gripper's path from home over the block, down, closed, lifted, over the disc and down
// (and open, with open_at_disc), its segments' durations fitted with the tail into the frames.
// Sets *total_s to the path's duration.
std::vector<Segment> GraspAndPlacePath(const ArmModel& arm, const Scene& scene,
                                       const DemoOptions& options, double* total_s) {
  const EpisodeOptions& eo = options.episode;
  const double block_z_m = (Table().top_z_cm + kBlockSizeCm / 2) / 100;
  const Eigen::Vector2d b = scene.block_xy_cm[scene.task.block] / 100;
  const Eigen::Vector2d d = scene.disc_xy_cm[scene.task.disc] / 100;
  const Eigen::Vector3d home = arm.GripperPose(DegToRad(arm.home_deg())).position_m;
  const Eigen::Vector3d above_block(b.x(), b.y(), block_z_m + options.approach_height_cm / 100);
  const Eigen::Vector3d at_block(b.x(), b.y(), block_z_m);
  const Eigen::Vector3d lifted(b.x(), b.y(), block_z_m + options.carry_height_cm / 100);
  const Eigen::Vector3d above_disc(d.x(), d.y(), lifted.z());
  const Eigen::Vector3d at_disc(d.x(), d.y(), block_z_m + options.place_clearance_cm / 100);
  auto horizontal_s = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    return std::max(options.min_move_s, (q - p).norm() / options.speed_m_s);
  };
  std::vector<Segment> path = {
      {home, above_block, horizontal_s(home, above_block), 100},
      {above_block, at_block, options.vertical_s, 100},
      {at_block, at_block, options.close_s, 0},
      {at_block, lifted, options.vertical_s, 0},
      {lifted, above_disc, horizontal_s(lifted, above_disc), 0},
      {above_disc, at_disc, options.vertical_s, 0},
  };
  if (options.open_at_disc) path.push_back({at_disc, at_disc, options.open_s, 100});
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

// The joint angles and gripper command at IK knots every ik_step_s along the path, with the
// gripper pointing down; FAILED_PRECONDITION where the arm cannot reach a point.
absl::Status SolveKnots(const ArmModel& arm, const std::vector<Segment>& path, double total_s,
                        const DemoOptions& options, std::vector<JointVector>* q,
                        std::vector<double>* gripper) {
  const int knots = static_cast<int>(std::ceil(total_s / options.ik_step_s)) + 1;
  q->resize(knots);
  gripper->resize(knots);
  IkOptions ik;
  ik.rest_rad = DegToRad(arm.home_deg());
  JointVector guess = ik.rest_rad;
  Pose target;
  target.rotation = PointingDown();
  for (int i = 0; i < knots; ++i) {
    double t = std::min(i * options.ik_step_s, total_s);
    size_t k = 0;
    while (k + 1 < path.size() && t > path[k].duration_s) t -= path[k++].duration_s;
    const Segment& s = path[k];
    const double a = MinimumJerk(std::clamp(t / s.duration_s, 0.0, 1.0));
    target.position_m = s.from_m + a * (s.to_m - s.from_m);
    const IkResult r = SolveIk(arm, target, guess, ik);
    if (r.position_error_m > 5e-4 || r.orientation_error_rad > 5e-3) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "the gripper cannot reach (%.1f, %.1f, %.1f) cm pointing down (IK error %.2f mm, %.3f "
          "rad)",
          100 * target.position_m.x(), 100 * target.position_m.y(), 100 * target.position_m.z(),
          1000 * r.position_error_m, r.orientation_error_rad));
    }
    (*q)[i] = guess = r.q_rad;
    (*gripper)[i] = s.gripper;
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Demonstration> Demonstrate(const ArmModel& arm, const Scene& scene,
                                          const DemoOptions& options) {
  RETURN_IF_ERROR(ValidateScene(scene));
  RETURN_IF_ERROR(ValidateEpisodeOptions(options.episode));
  if (!scene.task.given()) {
    return absl::InvalidArgumentError("scene.task: a demonstration needs a task (block and disc)");
  }
  const EpisodeOptions& eo = options.episode;
  double total_s = 0;
  const std::vector<Segment> path = GraspAndPlacePath(arm, scene, options, &total_s);
  std::vector<JointVector> q;
  std::vector<double> gripper;
  RETURN_IF_ERROR(SolveKnots(arm, path, total_s, options, &q, &gripper));
  const int knots = static_cast<int>(q.size());

  // Execute and record once per frame.
  ASSIGN_OR_RETURN(std::unique_ptr<Simulation> sim,
                   Simulation::Create(arm, scene, eo.physics_dt_s));
  const int steps_per_knot = static_cast<int>(std::lround(options.ik_step_s / eo.physics_dt_s));
  const int steps_per_frame = static_cast<int>(std::lround(eo.frame_duration_s / eo.physics_dt_s));
  const int64_t move_steps = static_cast<int64_t>(knots - 1) * steps_per_knot;
  const int64_t record_steps =
      move_steps + static_cast<int64_t>(std::lround(options.tail_s / eo.physics_dt_s));
  Demonstration demo;
  demo.frames.resize(eo.frames, kFrameDims);
  demo.frames.row(0) = sim->Observe().transpose();
  int recorded = 1;
  ArmCommand cmd;
  for (int64_t step = 1; step <= record_steps && recorded < eo.frames; ++step) {
    const int64_t i = std::min<int64_t>((step - 1) / steps_per_knot, knots - 2);
    const double a = std::min(1.0, static_cast<double>(step - i * steps_per_knot) / steps_per_knot);
    cmd.q_rad = q[i] + a * (q[i + 1] - q[i]);
    if (step <= move_steps) {
      cmd.qd_rad_s = (q[i + 1] - q[i]) / options.ik_step_s;
    } else {
      cmd.q_rad = q.back();
      cmd.qd_rad_s.setZero();
    }
    cmd.gripper = gripper[i + 1];
    sim->Step(cmd);
    if (step % steps_per_frame == 0) demo.frames.row(recorded++) = sim->Observe().transpose();
  }
  demo.last_moving_frame = recorded - 1;
  for (int k = recorded; k < eo.frames; ++k) demo.frames.row(k) = demo.frames.row(recorded - 1);
  if (!sim->grasps().empty()) {
    demo.grasp_frame = static_cast<int>(sim->grasps().front().time_s / eo.frame_duration_s);
  }
  demo.report = FinishEpisode(scene, q.back(), eo, FrameMatrix(), sim.get());
  return demo;
}

}  // namespace glean::sim
