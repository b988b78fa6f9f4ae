#include "cli/plan_files.h"

#include "absl/strings/str_cat.h"
#include "experiments/report_json.h"
#include "experiments/svg_plot.h"
#include "glean/v1/report.pb.h"

namespace glean::cli {

using experiments::Plot;
using experiments::PlotSeries;
using experiments::RenderSvg;

absl::StatusOr<std::string> PlanJson(const client::PlanResult& r) {
  v1::PlanFile file;
  file.set_model(r.model);
  file.set_version(static_cast<int32_t>(r.version));
  file.set_plan_id(r.plan_id);
  file.set_seed(r.seed);
  file.set_iterations(r.iterations);
  file.set_best_candidate(r.best_candidate);
  file.set_loss(r.loss);
  file.set_reconstruction(r.reconstruction);
  for (double c : r.complexity) file.add_complexity(c);
  file.set_kld_pq_sum(r.kld_pq_sum);
  file.set_kld_pq_mean(r.kld_pq_mean);
  file.set_goal_deviation(r.goal_deviation);
  file.set_wall_time_s(r.wall_time_s);
  file.set_queue_time_s(r.queue_time_s);
  for (const std::string& n : r.plan.names) file.add_names(n);
  for (const std::string& u : r.plan.units) file.add_units(u);
  for (int k = 0; k < r.plan.steps; ++k) {
    google::protobuf::ListValue* row = file.add_plan();
    for (int d = 0; d < r.plan.dims(); ++d) row->add_values()->set_number_value(r.plan.at(k, d));
  }
  return experiments::ReportJson(file);
}

std::string PlanSvg(const client::ModelInfo& info, const client::PlanResult& r,
                    const std::vector<double>& initial, const std::vector<double>& goal) {
  std::vector<Plot> plots;
  const int D = r.plan.dims();
  std::vector<double> steps(r.plan.steps);
  for (int k = 0; k < r.plan.steps; ++k) steps[k] = k;
  if (D == 2) {
    Plot xy;
    xy.title = absl::StrCat(r.model, " v", r.version, ": plan");
    xy.x_label = r.plan.names[0];
    xy.y_label = r.plan.names[1];
    xy.x_lo = info.dims[0].min, xy.x_hi = info.dims[0].max;
    xy.y_lo = info.dims[1].min, xy.y_hi = info.dims[1].max;
    PlotSeries path;
    for (int k = 0; k < r.plan.steps; ++k) {
      path.x.push_back(r.plan.at(k, 0));
      path.y.push_back(r.plan.at(k, 1));
    }
    path.label = "plan";
    path.width = 2;
    xy.series.push_back(path);
    if (info.goal_dims.size() == 2) {
      const double half = 0.02 * (info.dims[0].max - info.dims[0].min);
      xy.rects.push_back(
          {goal[0] - half, goal[1] - half, goal[0] + half, goal[1] + half, "#f4a582"});
    }
    plots.push_back(xy);
  }
  for (int d = 0; d < D; ++d) {
    Plot p;
    p.title = r.plan.units[d].empty() ? r.plan.names[d]
                                      : absl::StrCat(r.plan.names[d], " (", r.plan.units[d], ")");
    p.x_label = "step";
    PlotSeries s;
    s.x = steps;
    for (int k = 0; k < r.plan.steps; ++k) s.y.push_back(r.plan.at(k, d));
    s.label = "plan";
    p.series.push_back(s);
    PlotSeries start;
    start.x = {0, 0.5};
    start.y = {initial[d], initial[d]};
    start.color = "#2ca02c";
    start.width = 3;
    start.label = "initial";
    p.series.push_back(start);
    for (size_t g = 0; g < info.goal_dims.size(); ++g) {
      if (info.goal_dims[g] != d) continue;
      PlotSeries target;
      target.x = {r.plan.steps - 1.5, r.plan.steps - 1.0};
      target.y = {goal[g], goal[g]};
      target.color = "#d62728";
      target.width = 3;
      target.label = "goal";
      p.series.push_back(target);
    }
    plots.push_back(p);
  }
  return RenderSvg(plots, D == 2 ? 3 : 4, 300, 240);
}

}  // namespace glean::cli
