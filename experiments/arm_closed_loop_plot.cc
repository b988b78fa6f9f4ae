#include "experiments/arm_closed_loop_plot.h"

#include <algorithm>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "experiments/arm_plots.h"
#include "experiments/svg_plot.h"
#include "models/csv.h"
#include "sim/arm_frame.h"

namespace glean::experiments {
namespace {

// From light (early steps) to dark (late ones) in one hue: blue for the gripper, orange for the
// task block.
std::string Shade(bool gripper, double fraction) {
  const double f = std::clamp(fraction, 0.0, 1.0);
  const int light[3] = {gripper ? 0xc6 : 0xfd, gripper ? 0xdb : 0xd0, gripper ? 0xef : 0xa2};
  const int dark[3] = {gripper ? 0x08 : 0x7f, gripper ? 0x30 : 0x27, gripper ? 0x6b : 0x04};
  int c[3];
  for (int i = 0; i < 3; ++i) c[i] = static_cast<int>(light[i] + f * (dark[i] - light[i]));
  return absl::StrFormat("#%02x%02x%02x", c[0], c[1], c[2]);
}

// Dim `x` (and, for a top view, `x + 1`) of `t` over frames from..T-1; a height plot has the
// frame as its x.
PlotSeries Path(const models::Trajectory& t, int x, bool top_view, int from) {
  PlotSeries s;
  for (int k = from; k < t.rows(); ++k) {
    s.x.push_back(top_view ? t(k, x) : k);
    s.y.push_back(top_view ? t(k, x + 1) : t(k, x + 2));
  }
  return s;
}

// One panel: the gripper and the task block, as seen from above or their heights over time.
Plot ClosedLoopPanel(const std::string& title, const std::vector<models::Trajectory>& plans,
                     const models::Trajectory& executed, int task_block, bool top_view) {
  Plot p;
  p.title = title;
  p.x_label = top_view ? "x (cm)" : "frame";
  p.y_label = top_view ? "y (cm)" : "z (cm)";
  const int dims[2] = {sim::kGripperXyzDim, sim::BlockXyzDim(task_block)};
  for (int which = 0; which < 2; ++which) {
    for (size_t t = 1; t < plans.size(); ++t) {
      PlotSeries future = Path(plans[t], dims[which], top_view, static_cast<int>(t) + 1);
      future.color = Shade(which == 0, static_cast<double>(t) / plans.size());
      future.width = 0.6;
      future.opacity = 0.6;
      p.series.push_back(std::move(future));
    }
    PlotSeries first = Path(plans[0], dims[which], top_view, 0);
    first.color = which == 0 ? "#d62728" : "#9467bd";
    first.dashed = true;
    first.width = 1.5;
    first.label = which == 0 ? "gripper, first plan" : "task block, first plan";
    p.series.push_back(std::move(first));
    PlotSeries done = Path(executed, dims[which], top_view, 0);
    done.color = which == 0 ? "#000000" : "#7f2704";
    done.width = 2;
    done.label = which == 0 ? "gripper, executed" : "task block, executed";
    p.series.push_back(std::move(done));
  }
  return p;
}

}  // namespace

absl::Status SaveClosedLoopTrajectories(const std::string& out_dir, const ArmRun& run,
                                        const client::Trajectory& executed,
                                        const std::vector<client::Trajectory>& plans) {
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(
      RunTrajectoryPath(out_dir, run.model, run.version, run.test, "closedloop_executed"),
      models::TrajectoryToCsv(ToMatrix(executed), executed.names)));
  std::vector<models::Trajectory> matrices;
  matrices.reserve(plans.size());
  for (const client::Trajectory& p : plans) matrices.push_back(ToMatrix(p));
  return WriteFileAtomically(
      RunTrajectoryPath(out_dir, run.model, run.version, run.test, "closedloop_steps"),
      models::SequencesToCsv(matrices));
}

absl::StatusOr<bool> WriteClosedLoopPlot(const std::string& out_dir,
                                         const std::vector<client::ModelInfo>& models,
                                         const std::vector<ArmTestCase>& tests) {
  std::vector<Plot> plots;
  for (const client::ModelInfo& m : models) {
    for (int k = 0; k < std::min<int>(kClosedLoopPlottedTests, tests.size()); ++k) {
      const std::optional<models::Trajectory> executed =
          ReadRunTrajectory(out_dir, m.name, m.version, k, "closedloop_executed");
      absl::StatusOr<std::vector<models::Trajectory>> plans = models::ReadSequencesCsv(
          RunTrajectoryPath(out_dir, m.name, m.version, k, "closedloop_steps"));
      const int block = tests[k].scene.task_block;
      if (!executed.has_value() || !plans.ok() || plans->empty() || block < 0) continue;
      const std::string name = absl::StrCat(m.name, " test ", k);
      plots.push_back(ClosedLoopPanel(name + ": top view", *plans, *executed, block, true));
      plots.push_back(ClosedLoopPanel(name + ": height", *plans, *executed, block, false));
    }
  }
  if (plots.empty()) return false;
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(out_dir + "/closed_loop.svg", RenderSvg(plots, 2, 420, 360)));
  return true;
}

}  // namespace glean::experiments
