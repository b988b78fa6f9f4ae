#include "client/remote_plan_command.h"

#include <cstdio>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "client/dim_list.h"
#include "client/planner_client.h"
#include "client/progress.h"
#include "client/svg_plot.h"
#include "models/csv.h"

namespace glean::cli {
namespace {

absl::StatusOr<models::Trajectory> ReadOneSequence(const std::string& path, int dims) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  auto table = models::ParseCsv(text);
  if (!table.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", table.status().message()));
  }
  auto seqs = models::SequencesFromCsv(*table);
  if (!seqs.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", seqs.status().message()));
  }
  if (seqs->size() != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": holds ", seqs->size(), " sequences; need one"));
  }
  if ((*seqs)[0].cols() != dims) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": has ", (*seqs)[0].cols(), " dims; the model has ", dims));
  }
  return (*seqs)[0];
}

std::string SiblingPath(const std::string& csv_path, const std::string& extension) {
  const std::string stem =
      absl::EndsWith(csv_path, ".csv") ? csv_path.substr(0, csv_path.size() - 4) : csv_path;
  return stem + extension;
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      absl::StrAppendFormat(&out, "\\u%04x", c);
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string JsonNumbers(const std::vector<double>& values) {
  return absl::StrCat(
      "[",
      absl::StrJoin(values, ", ",
                    [](std::string* out, double v) { absl::StrAppendFormat(out, "%.17g", v); }),
      "]");
}

std::string PlanJson(const client::PlanResult& r) {
  std::vector<std::string> names, units, rows;
  for (const std::string& n : r.plan.names) names.push_back(JsonString(n));
  for (const std::string& u : r.plan.units) units.push_back(JsonString(u));
  for (int k = 0; k < r.plan.steps; ++k) {
    std::vector<double> row(r.plan.values.begin() + k * r.plan.dims(),
                            r.plan.values.begin() + (k + 1) * r.plan.dims());
    rows.push_back(JsonNumbers(row));
  }
  return absl::StrCat(
      "{\n  \"model\": ", JsonString(r.model), ",\n  \"version\": ", r.version,
      ",\n  \"plan_id\": ", JsonString(r.plan_id), ",\n  \"seed\": ", r.seed,
      ",\n  \"iterations\": ", r.iterations, ",\n  \"best_candidate\": ", r.best_candidate,
      ",\n  \"loss\": ", absl::StrFormat("%.17g", r.loss),
      ",\n  \"reconstruction\": ", absl::StrFormat("%.17g", r.reconstruction),
      ",\n  \"complexity\": ", JsonNumbers(r.complexity),
      ",\n  \"kld_pq_sum\": ", absl::StrFormat("%.17g", r.kld_pq_sum),
      ",\n  \"kld_pq_mean\": ", absl::StrFormat("%.17g", r.kld_pq_mean),
      ",\n  \"goal_deviation\": ", absl::StrFormat("%.17g", r.goal_deviation),
      ",\n  \"wall_time_s\": ", absl::StrFormat("%.6f", r.wall_time_s),
      ",\n  \"queue_time_s\": ", absl::StrFormat("%.6f", r.queue_time_s), ",\n  \"names\": [",
      absl::StrJoin(names, ", "), "],\n  \"units\": [", absl::StrJoin(units, ", "),
      "],\n  \"plan\": [\n    ", absl::StrJoin(rows, ",\n    "), "\n  ]\n}\n");
}

// One panel per dim over time, the goal's value marked at the last step; for a 2D model also the
// path in the plane.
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

}  // namespace

absl::Status RunRemotePlan(const RemotePlanCommand& command) {
  client::ConnectionOptions connection;
  connection.deadline = command.deadline;
  ASSIGN_OR_RETURN(std::unique_ptr<client::Planner> planner,
                   client::Planner::Connect(command.server, connection));
  ASSIGN_OR_RETURN(client::ModelInfo info, planner->GetModel(command.model, command.version));
  const int D = static_cast<int>(info.dims.size());
  ASSIGN_OR_RETURN(models::Trajectory init, ReadOneSequence(command.init_csv, D));
  ASSIGN_OR_RETURN(models::Trajectory goal_traj, ReadOneSequence(command.goal_csv, D));

  client::PlanRequest request;
  request.model = command.model;
  request.version = info.version;
  for (int d = 0; d < D; ++d) request.initial.push_back(init(0, d));
  for (int g : info.goal_dims) request.goal.push_back(goal_traj(goal_traj.rows() - 1, g));
  request.iterations = command.iterations;
  request.rate = command.rate;
  request.candidates = command.candidates;
  request.seed = command.seed;
  std::vector<std::string> names;
  for (const client::DimensionInfo& d : info.dims) names.push_back(d.name);
  request.hold_frames = command.hold_frames;
  ASSIGN_OR_RETURN(request.hold_dims, ParseDimList(command.hold_dims, names, "hold_dims"));
  const int iterations = command.iterations > 0 ? command.iterations : info.default_iterations;
  request.progress_interval = std::max(1, iterations / 50);

  ProgressLine line(0, iterations, "iteration");
  absl::StatusOr<client::PlanResult> result = planner->Plan(
      request,
      [&](const client::PlanProgress& p) {
        line.Update(p.iteration, absl::StrFormat("best %.4f  mean %.4f  goal error %.2e  kld %.3f",
                                                 p.best_loss, p.mean_loss, p.goal_error, p.kld));
        return command.stop_requested == nullptr || !command.stop_requested->load();
      },
      [&](const client::PlanAccepted& a) {
        std::fprintf(stderr, "plan %s accepted by %s (%s v%lld), %d ahead in the queue\n",
                     a.plan_id.c_str(), command.server.c_str(), a.model.c_str(),
                     static_cast<long long>(a.version), a.queue_position);
      });
  line.Finish();
  if (!result.ok()) return result.status();

  models::Trajectory plan(result->plan.steps, D);
  for (int k = 0; k < plan.rows(); ++k) {
    for (int d = 0; d < D; ++d) plan(k, d) = result->plan.at(k, d);
  }
  const size_t slash = command.out_csv.rfind('/');
  if (slash != std::string::npos && slash > 0) {
    RETURN_IF_ERROR(MakeDirectories(command.out_csv.substr(0, slash)));
  }
  RETURN_IF_ERROR(
      WriteFileAtomically(command.out_csv, models::TrajectoryToCsv(plan, result->plan.names)));
  const std::string json_path = SiblingPath(command.out_csv, ".json");
  const std::string svg_path = SiblingPath(command.out_csv, ".svg");
  RETURN_IF_ERROR(WriteFileAtomically(json_path, PlanJson(*result)));
  RETURN_IF_ERROR(
      WriteFileAtomically(svg_path, PlanSvg(info, *result, request.initial, request.goal)));
  std::printf(
      "plan %s with %s v%lld (seed %llu): candidate %d, loss %.4f, goal deviation %.3e, "
      "KLD_pq %.3f (%.4f per step), %d iterations in %.0f ms (queued %.0f ms)\n"
      "wrote %s, %s, %s\n",
      result->plan_id.c_str(), result->model.c_str(), static_cast<long long>(result->version),
      static_cast<unsigned long long>(result->seed), result->best_candidate, result->loss,
      result->goal_deviation, result->kld_pq_sum, result->kld_pq_mean, result->iterations,
      result->wall_time_s * 1e3, result->queue_time_s * 1e3, command.out_csv.c_str(),
      json_path.c_str(), svg_path.c_str());
  return absl::OkStatus();
}

}  // namespace glean::cli
