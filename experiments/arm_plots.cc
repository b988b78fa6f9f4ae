#include "experiments/arm_plots.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "experiments/svg_plot.h"
#include "models/csv.h"
#include "sim/arm_frame.h"

namespace glean::experiments {
namespace {

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

// Predicted sensory (top) and motor (bottom) dims over time for one test, one column per model
// and one for the ground truth (the paper's Fig. exp2plangen).
std::string PlanGenerationSvg(const std::vector<std::pair<std::string, models::Trajectory>>& plans,
                              const models::Trajectory& truth) {
  std::vector<std::pair<std::string, const models::Trajectory*>> columns;
  columns.reserve(plans.size() + 1);
  for (const auto& [name, t] : plans) columns.push_back({name, &t});
  columns.push_back({"ground truth", &truth});
  std::vector<Plot> row_sensory, row_motor;
  for (const auto& [name, t] : columns) {
    for (int part = 0; part < 2; ++part) {
      Plot p;
      p.title = absl::StrCat(name, part == 0 ? ": sensory (cm)" : ": motor (deg, gripper)");
      p.x_label = "step";
      p.y_lo = -30, p.y_hi = 120;
      const int from = part == 0 ? sim::kProprioDims : 0;
      const int to = part == 0 ? sim::kFrameDims : sim::kProprioDims;
      for (int d = from; d < to; ++d) {
        PlotSeries s;
        s.color = kColors[(d - from) % 10];
        for (int k = 0; k < t->rows(); ++k) s.x.push_back(k), s.y.push_back((*t)(k, d));
        if (name != "ground truth") {
          PlotSeries g = s;
          g.y.clear();
          for (int k = 0; k < truth.rows(); ++k) g.y.push_back(truth(k, d));
          g.dashed = true;
          g.opacity = 0.5;
          p.series.push_back(g);
        }
        p.series.push_back(s);
      }
      (part == 0 ? row_sensory : row_motor).push_back(p);
    }
  }
  std::vector<Plot> all = row_sensory;
  all.insert(all.end(), row_motor.begin(), row_motor.end());
  return RenderSvg(all, static_cast<int>(columns.size()), 320, 260);
}

// Top views of executed episodes, one panel per model: the discs (grey squares of the disc's
// diameter), the gripper's path and the blocks where they ended, in one colour per episode.
std::string ExecutedTopViewSvg(
    const std::vector<std::pair<std::string, std::vector<std::pair<int, models::Trajectory>>>>&
        executed,
    const std::vector<ArmTestCase>& tests, const client::SimulatorInfo& sim) {
  std::vector<Plot> plots;
  for (const auto& [name, episodes] : executed) {
    Plot p;
    p.title = absl::StrCat(name, ": executed (top view)");
    p.x_label = "x (cm)";
    p.y_label = "y (cm)";
    p.x_lo = sim.table_x_min_cm, p.x_hi = sim.table_x_max_cm;
    p.y_lo = sim.table_y_min_cm, p.y_hi = sim.table_y_max_cm;
    for (const auto& [test, frames] : episodes) {
      const std::string color = kColors[test % 10];
      const client::SimScene& scene = tests[test].scene;
      const double r = sim.disc_diameter_cm / 2;
      for (const auto& [x, y] : scene.discs_cm)
        p.rects.push_back({x - r, y - r, x + r, y + r, "#dddddd"});
      PlotSeries gripper;
      gripper.color = color;
      gripper.opacity = 0.7;
      for (int k = 0; k < frames.rows(); ++k) {
        gripper.x.push_back(frames(k, sim::kGripperXyzDim));
        gripper.y.push_back(frames(k, sim::kGripperXyzDim + 1));
      }
      p.series.push_back(gripper);
      // Each block's final footprint, in the episode's colour.
      const double half = sim.block_size_cm / 2;
      for (int b = 0; b < sim::kBlocks; ++b) {
        const int dim = sim::BlockXyzDim(b);
        const double x = frames(frames.rows() - 1, dim), y = frames(frames.rows() - 1, dim + 1);
        p.rects.push_back({x - half, y - half, x + half, y + half, color});
      }
    }
    plots.push_back(p);
  }
  return RenderSvg(plots, std::min<int>(3, std::max<size_t>(1, plots.size())), 360, 360);
}

}  // namespace

std::string RunTrajectoryPath(const std::string& out_dir, const std::string& model, int64_t version,
                              int test, const char* what) {
  return absl::StrFormat("%s/runs/%s_v%d_test%d_%s.csv", out_dir, model, version, test, what);
}

models::Trajectory ToMatrix(const client::Trajectory& t) {
  models::Trajectory m(t.steps, t.dims());
  for (int k = 0; k < t.steps; ++k) {
    for (int d = 0; d < t.dims(); ++d) m(k, d) = t.at(k, d);
  }
  return m;
}

absl::Status SaveRunTrajectories(const std::string& out_dir, const ArmRun& run,
                                 const client::Trajectory& plan,
                                 const client::Trajectory& executed) {
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(RunTrajectoryPath(out_dir, run.model, run.version, run.test, "plan"),
                          models::TrajectoryToCsv(ToMatrix(plan), plan.names)));
  if (executed.steps > 0) {
    GLEAN_RETURN_IF_ERROR(WriteFileAtomically(
        RunTrajectoryPath(out_dir, run.model, run.version, run.test, "executed"),
        models::TrajectoryToCsv(ToMatrix(executed), executed.names)));
  }
  return absl::OkStatus();
}

std::optional<models::Trajectory> ReadRunTrajectory(const std::string& out_dir,
                                                    const std::string& model, int64_t version,
                                                    int test, const char* what) {
  absl::StatusOr<std::vector<models::Trajectory>> seqs =
      models::ReadSequencesCsv(RunTrajectoryPath(out_dir, model, version, test, what));
  if (!seqs.ok() || seqs->size() != 1) return std::nullopt;
  return (*seqs)[0];
}

absl::Status WriteArmPlots(const std::string& out_dir, const std::vector<client::ModelInfo>& models,
                           const std::vector<ArmTestCase>& tests,
                           const client::SimulatorInfo& sim) {
  if (tests.empty()) return absl::OkStatus();
  std::vector<std::pair<std::string, models::Trajectory>> plans;
  std::vector<std::pair<std::string, std::vector<std::pair<int, models::Trajectory>>>> executed;
  for (const client::ModelInfo& m : models) {
    if (auto t = ReadRunTrajectory(out_dir, m.name, m.version, 0, "plan")) {
      plans.push_back({m.name, *std::move(t)});
    }
    std::vector<std::pair<int, models::Trajectory>> episodes;
    for (int k = 0; k < std::min<int>(4, tests.size()); ++k) {
      if (auto t = ReadRunTrajectory(out_dir, m.name, m.version, k, "executed")) {
        episodes.push_back({k, *std::move(t)});
      }
    }
    if (!episodes.empty()) executed.push_back({m.name, episodes});
  }
  if (!plans.empty()) {
    GLEAN_RETURN_IF_ERROR(WriteFileAtomically(out_dir + "/plan_generation.svg",
                                              PlanGenerationSvg(plans, tests[0].truth)));
  }
  if (!executed.empty()) {
    GLEAN_RETURN_IF_ERROR(WriteFileAtomically(out_dir + "/executed_top_view.svg",
                                              ExecutedTopViewSvg(executed, tests, sim)));
  }
  return absl::OkStatus();
}

}  // namespace glean::experiments
