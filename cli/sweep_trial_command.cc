// `glean sweep-trial`: one trial of a sweep, trained with `glean train`'s code and then scored.
#include <unistd.h>

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "cli/sweep_command.h"
#include "cli/train_command.h"
#include "google/protobuf/text_format.h"
#include "models/csv.h"
#include "models/io/model_file.h"
#include "sweep/sim_score.h"
#include "sweep/sweep_layout.h"
#include "sweep/validation_score.h"

namespace glean::cli {
namespace {

bool Exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

// `result` (the validation figures; none for a refit) with the trial's training figures, written
// to `path`: the mark that the trial is done.
absl::Status WriteTrainingFigures(const models::Model& model, int trial,
                                  glean::v1::SweepTrialResult result, const std::string& path) {
  result.set_index(trial);
  result.set_final_reconstruction(model.provenance.final_reconstruction);
  for (double k : model.provenance.final_kld) result.add_final_kld(k);
  result.set_train_wall_s(model.provenance.wall_time_s);
  std::string text;
  google::protobuf::TextFormat::PrintToString(result, &text);
  return WriteFileAtomically(path, text);
}

}  // namespace

absl::Status RunSweepTrial(const SweepTrialCommand& c) {
  ASSIGN_OR_RETURN(glean::v1::SweepPlan plan, sweep::ReadSweepPlan(c.dir));
  const bool refit = c.trial == sweep::RefitIndex(plan);
  const std::string config_path = sweep::TrialConfigPath(c.dir, c.trial);
  if (c.trial < 0 || c.trial > plan.trials_size() || (refit && !Exists(config_path))) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--trial = ", c.trial, "; sweep ", plan.id(), " has trials 0..", plan.trials_size() - 1,
        refit ? " (its refit is laid out by glean sweep --refit)" : ""));
  }
  const std::string result_path = sweep::TrialResultPath(c.dir, c.trial);
  if (Exists(result_path)) {
    std::fprintf(stderr, "trial %d of sweep %s is scored already\n", c.trial, plan.id().c_str());
    return absl::OkStatus();
  }
  const std::string train_dir = sweep::TrialTrainDir(c.dir, c.trial);
  if (!Exists(train_dir + "/model.pb")) {
    TrainCommand train;
    train.config_path = config_path;
    train.out_dir = train_dir;
    train.resume = Exists(train_dir + "/checkpoint.pb");
    train.threads = c.threads;
    train.stop_requested = c.stop_requested;
    RETURN_IF_ERROR(RunTrain(train));
  }
  ASSIGN_OR_RETURN(models::Model model, models::ReadModelFile(train_dir + "/model.pb"));
  if (refit) {
    RETURN_IF_ERROR(WriteTrainingFigures(model, c.trial, {}, result_path));
    std::fprintf(stderr, "refit (trial %d) of sweep %s: trained, REC/T %.4f\n", c.trial,
                 plan.id().c_str(), model.provenance.final_reconstruction);
    return absl::OkStatus();
  }
  ASSIGN_OR_RETURN(std::vector<models::Trajectory> validation,
                   models::ReadSequencesCsv(sweep::ValidationPath(c.dir)));
  const absl::Time start = absl::Now();
  glean::v1::SweepTrialResult result;
  if (plan.sim_address().empty()) {
    ASSIGN_OR_RETURN(
        result, sweep::ScoreOnValidation(model, validation, plan.config().scoring(), c.threads));
  } else {
    ASSIGN_OR_RETURN(
        result, sweep::ScoreInSimulator(model, validation, sweep::ValidationScenesPath(c.dir),
                                        plan.config().scoring(), c.threads, plan.sim_address()));
  }
  result.set_score_wall_s(absl::ToDoubleSeconds(absl::Now() - start));
  RETURN_IF_ERROR(WriteTrainingFigures(model, c.trial, result, result_path));
  std::fprintf(stderr, "trial %d of sweep %s: validation RMSE %.4f, GD %.2e over %d plans\n",
               c.trial, plan.id().c_str(), result.rmse(), result.gd(), result.plans());
  return absl::OkStatus();
}

}  // namespace glean::cli
