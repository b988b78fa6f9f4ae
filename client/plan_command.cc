#include "client/plan_command.h"

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "client/dim_list.h"
#include "client/progress.h"
#include "models/csv.h"
#include "models/io/model_file.h"
#include "models/plan.h"

namespace glean::cli {
namespace {

absl::StatusOr<models::Trajectory> ReadTrajectory(const std::string& path, int dims) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  auto table = models::ParseCsv(text);
  if (!table.ok())
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", table.status().message()));
  auto seqs = models::SequencesFromCsv(*table);
  if (!seqs.ok())
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", seqs.status().message()));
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

}  // namespace

absl::Status RunPlan(const PlanCommand& command) {
  ASSIGN_OR_RETURN(models::Model model, models::ReadModelFile(command.model_path));
  const int D = model.spec.codec.raw_dims();
  ASSIGN_OR_RETURN(models::Trajectory init, ReadTrajectory(command.init_csv, D));
  ASSIGN_OR_RETURN(models::Trajectory goal_traj, ReadTrajectory(command.goal_csv, D));
  std::vector<int> goal_dims = model.spec.goal_dims;
  if (goal_dims.empty()) {
    for (int j = 0; j < D; ++j) goal_dims.push_back(j);
  }
  models::VecX<double> goal(goal_dims.size());
  for (size_t g = 0; g < goal_dims.size(); ++g)
    goal[g] = goal_traj(goal_traj.rows() - 1, goal_dims[g]);

  models::PlanOptions options = models::DefaultPlanOptions(model);
  if (command.iterations > 0) options.iterations = command.iterations;
  if (command.rate > 0) options.rate = command.rate;
  if (command.candidates > 0) options.candidates = command.candidates;
  options.seed = command.seed;
  options.threads = command.threads;
  options.progress_interval = std::max(1, options.iterations / 50);
  std::vector<std::string> names;
  for (const auto& d : model.spec.codec.dims()) names.push_back(d.name);
  options.hold_frames = command.hold_frames;
  ASSIGN_OR_RETURN(options.hold_dims, ParseDimList(command.hold_dims, names, "hold_dims"));

  ProgressLine line(0, options.iterations, "iteration");
  const absl::Time start = absl::Now();
  auto plan = models::Plan(
      model, init.row(0).transpose(), goal, options, [&](const models::PlanProgress& p) {
        line.Update(p.iteration, absl::StrFormat("best %.4f  mean %.4f  goal error %.2e  kld %.3f",
                                                 p.best_loss, p.mean_loss, p.goal_error, p.kld));
        return true;
      });
  line.Finish();
  if (!plan.ok()) return plan.status();
  if (!command.out_csv.empty()) {
    RETURN_IF_ERROR(
        WriteFileAtomically(command.out_csv, models::TrajectoryToCsv(plan->plan, names)));
  }
  std::printf(
      "plan with %s (seed %llu): candidate %d of %d, loss %.4f, goal error %.3e, KLD_pq %.3f "
      "(%.4f per step), %d iterations in %.0f ms\n",
      model.name.c_str(), static_cast<unsigned long long>(command.seed), plan->best_candidate,
      options.candidates, plan->loss, plan->goal_error, plan->kld_sum, plan->kld_mean,
      plan->iterations, absl::ToDoubleMilliseconds(absl::Now() - start));
  return absl::OkStatus();
}

}  // namespace glean::cli
