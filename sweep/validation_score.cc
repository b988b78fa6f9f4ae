#include "sweep/validation_score.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "base/progress_line.h"
#include "base/status_macros.h"

namespace glean::sweep {
namespace {

std::vector<int> GoalDims(const models::Model& model) {
  std::vector<int> dims = model.spec.goal_dims;
  if (dims.empty()) {
    for (int d = 0; d < model.spec.codec.raw_dims(); ++d) dims.push_back(d);
  }
  return dims;
}

}  // namespace

PlanFigures ScorePlan(const models::Model& model, const models::Trajectory& plan,
                      const models::Trajectory& truth) {
  const std::vector<int> dims = GoalDims(model);
  const auto& codec = model.spec.codec.dims();
  double sum = 0, last = 0;
  const int steps = static_cast<int>(truth.rows());
  for (int k = 0; k < steps; ++k) {
    for (int d : dims) {
      const double e = (plan(k, d) - truth(k, d)) / (codec[d].max - codec[d].min);
      sum += e * e;
      if (k == steps - 1) last += e * e;
    }
  }
  return {std::sqrt(sum / (static_cast<double>(steps) * dims.size())), last};
}

absl::StatusOr<glean::v1::SweepTrialResult> ScoreOnValidation(
    const models::Model& model, const std::vector<models::Trajectory>& validation,
    const glean::v1::SweepScoring& scoring, int threads, const PlanVisitor& visit) {
  const int runs = scoring.runs() > 0 ? scoring.runs() : 1;
  const std::vector<int> dims = GoalDims(model);
  glean::v1::SweepTrialResult result;
  double rmse = 0, gd = 0, kld = 0;
  int plans = 0;
  ProgressLine progress(0, static_cast<int64_t>(validation.size()) * runs, "validation plans");
  for (size_t i = 0; i < validation.size(); ++i) {
    const models::Trajectory& truth = validation[i];
    models::VecX<double> goal(dims.size());
    for (size_t i = 0; i < dims.size(); ++i) goal(i) = truth(truth.rows() - 1, dims[i]);
    for (int run = 0; run < runs; ++run) {
      models::PlanOptions options = models::DefaultPlanOptions(model);
      if (scoring.iterations() > 0) options.iterations = scoring.iterations();
      options.seed = run;
      options.threads = threads;
      GLEAN_ASSIGN_OR_RETURN(models::PlanResult plan,
                             models::Plan(model, truth.row(0).transpose(), goal, options));
      const PlanFigures f = ScorePlan(model, plan.plan, truth);
      rmse += f.rmse, gd += f.gd, kld += plan.kld_sum;
      ++plans;
      if (visit) GLEAN_RETURN_IF_ERROR(visit(static_cast<int>(i), plan));
      progress.Update(plans, absl::StrFormat("mean RMSE %.4f", rmse / plans));
    }
  }
  progress.Finish();
  result.set_rmse(rmse / plans);
  result.set_gd(gd / plans);
  result.set_kld_pq(kld / plans);
  result.set_plans(plans);
  return result;
}

}  // namespace glean::sweep
