#include "experiments/arm_scoring.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/strings/str_join.h"
#include "sim/arm_frame.h"

namespace glean::experiments {
namespace {

using sim::kFrameDims;
constexpr int kFirstSensoryDim = sim::kProprioDims;

// Scale of dim d to [0, 1] by the model's codec range.
double Scaled(const client::ModelInfo& m, int d, double v) {
  return (v - m.dims[d].min) / (m.dims[d].max - m.dims[d].min);
}

}  // namespace

TrajectoryScore ScoreTrajectory(const client::ModelInfo& m, const client::Trajectory& trajectory,
                                const models::Trajectory& truth) {
  TrajectoryScore score;
  double se = 0;
  int n = 0;
  for (int k = 0; k < trajectory.steps; ++k) {
    for (int d = kFirstSensoryDim; d < kFrameDims; ++d) {
      const double e = Scaled(m, d, trajectory.at(k, d)) - Scaled(m, d, truth(k, d));
      se += e * e;
      ++n;
    }
  }
  score.rmse = n > 0 ? std::sqrt(se / n) : 0;
  const int last = trajectory.steps - 1;
  for (int d = kFirstSensoryDim; d < kFrameDims && last >= 0; ++d) {
    const double e = Scaled(m, d, trajectory.at(last, d)) - Scaled(m, d, truth(last, d));
    score.gd += e * e;
  }
  return score;
}

int ClampCommands(const client::SimulatorInfo& sim, client::Trajectory* plan) {
  int clamped = 0;
  for (int k = 0; k < plan->steps; ++k) {
    for (int d = 0; d < static_cast<int>(sim.command_dims.size()); ++d) {
      const int dim = sim.command_dims[d];
      const bool joint = dim < static_cast<int>(sim.joints.size());
      const double lo = joint ? sim.joints[dim].min_deg : sim.gripper_min;
      const double hi = joint ? sim.joints[dim].max_deg : sim.gripper_max;
      double& v = plan->values[static_cast<size_t>(k) * plan->dims() + dim];
      const double c = std::clamp(v, lo, hi);
      if (c != v) ++clamped, v = c;
    }
  }
  return clamped;
}

void RecordEpisode(const client::EpisodeReport& report, ArmRun* run) {
  run->success = report.success;
  run->placement_error_cm = report.placement_error_cm;
  std::vector<std::string> kinds;
  for (const client::EpisodeFailure& f : report.failures) kinds.push_back(f.kind);
  run->failures = absl::StrJoin(kinds, ",");
  for (const client::PerturbationOutcome& p : report.perturbations) {
    ++(p.applied ? run->perturbations_applied : run->perturbations_not_applied);
  }
  run->late_frames = report.late_steps;
  if (!report.grasps.empty()) {
    const client::GraspEvent& g = report.grasps.front();
    run->grasp_frame = g.frame;
    run->grasp_offset_x_cm = g.offset_x_cm;
    run->grasp_offset_y_cm = g.offset_y_cm;
  }
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const size_t rank = static_cast<size_t>(std::ceil(q * values.size()));
  return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace glean::experiments
