#include "cli/plan_command.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "base/atomic_file.h"
#include "base/progress_line.h"
#include "base/status_macros.h"
#include "cli/dim_list.h"
#include "cli/plan_files.h"
#include "models/csv.h"

namespace glean::cli {
namespace {

absl::StatusOr<models::Trajectory> ReadOneSequence(const std::string& path, int dims) {
  absl::StatusOr<std::vector<models::Trajectory>> seqs = models::ReadSequencesCsv(path);
  if (!seqs.ok()) return seqs.status();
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

// The request from the command's files and options, for `info`'s model.
absl::StatusOr<client::PlanRequest> MakeRequest(const PlanCommand& command,
                                                const client::ModelInfo& info) {
  const int D = static_cast<int>(info.dims.size());
  GLEAN_ASSIGN_OR_RETURN(models::Trajectory init, ReadOneSequence(command.init_csv, D));
  GLEAN_ASSIGN_OR_RETURN(models::Trajectory goal, ReadOneSequence(command.goal_csv, D));
  client::PlanRequest request;
  request.model = info.name;
  request.version = info.version;
  for (int d = 0; d < D; ++d) request.initial.push_back(init(0, d));
  for (int g : info.goal_dims) request.goal.push_back(goal(goal.rows() - 1, g));
  request.options = command.options;
  std::vector<std::string> names;
  for (const client::DimensionInfo& d : info.dims) names.push_back(d.name);
  GLEAN_ASSIGN_OR_RETURN(request.options.hold_dims,
                         ParseDimList(command.hold_dims, names, "hold_dims"));
  const int iterations =
      command.options.iterations > 0 ? command.options.iterations : info.default_iterations;
  request.options.progress_interval = std::max(1, iterations / 50);
  return request;
}

std::string SiblingPath(const std::string& csv_path, const std::string& extension) {
  const std::string stem =
      absl::EndsWith(csv_path, ".csv") ? csv_path.substr(0, csv_path.size() - 4) : csv_path;
  return stem + extension;
}

// The CSV and, when asked, the JSON and the SVG beside it; returns the paths written.
absl::StatusOr<std::vector<std::string>> WritePlanFiles(const PlanCommand& command,
                                                        const client::ModelInfo& info,
                                                        const client::PlanRequest& request,
                                                        const client::PlanResult& result) {
  if (command.out_csv.empty()) return std::vector<std::string>();
  const size_t slash = command.out_csv.rfind('/');
  if (slash != std::string::npos && slash > 0) {
    GLEAN_RETURN_IF_ERROR(MakeDirectories(command.out_csv.substr(0, slash)));
  }
  const client::Trajectory& p = result.plan;
  models::Trajectory plan(p.steps, p.dims());
  for (int k = 0; k < plan.rows(); ++k) {
    for (int d = 0; d < plan.cols(); ++d) plan(k, d) = p.at(k, d);
  }
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(command.out_csv, models::TrajectoryToCsv(plan, p.names)));
  std::vector<std::string> written = {command.out_csv};
  if (!command.json_and_svg) return written;
  written.push_back(SiblingPath(command.out_csv, ".json"));
  written.push_back(SiblingPath(command.out_csv, ".svg"));
  GLEAN_ASSIGN_OR_RETURN(const std::string json, PlanJson(result));
  GLEAN_RETURN_IF_ERROR(WriteFileAtomically(written[1], json));
  GLEAN_RETURN_IF_ERROR(
      WriteFileAtomically(written[2], PlanSvg(info, result, request.initial, request.goal)));
  return written;
}

}  // namespace

absl::Status RunPlan(const PlanCommand& command, PlanBackend* backend) {
  const client::ModelInfo& info = backend->model();
  GLEAN_ASSIGN_OR_RETURN(const client::PlanRequest request, MakeRequest(command, info));
  const int iterations =
      command.options.iterations > 0 ? command.options.iterations : info.default_iterations;
  ProgressLine line(0, iterations, "iteration");
  absl::StatusOr<client::PlanResult> result =
      backend->Plan(request, [&](const client::PlanProgress& p) {
        line.Update(p.iteration,
                    absl::StrFormat("best %.4f  mean %.4f  goal deviation %.2e  kld %.3f",
                                    p.best_loss, p.mean_loss, p.goal_deviation, p.kld));
        return command.stop_requested == nullptr || !command.stop_requested->load();
      });
  line.Finish();
  if (!result.ok()) return result.status();
  GLEAN_ASSIGN_OR_RETURN(const std::vector<std::string> written,
                         WritePlanFiles(command, info, request, *result));
  std::printf("%s\n", backend->Summary(request, *result).c_str());
  if (command.json_and_svg) std::printf("wrote %s\n", absl::StrJoin(written, ", ").c_str());
  return absl::OkStatus();
}

}  // namespace glean::cli
