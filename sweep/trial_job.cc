#include "sweep/trial_job.h"

#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "google/protobuf/text_format.h"
#include "models/csv.h"
#include "models/io/model_file.h"
#include "sweep/sim_score.h"
#include "sweep/sweep_directory.h"
#include "sweep/validation_score.h"
#include "train/train_job.h"
#include "train/train_outputs.h"

namespace glean::sweep {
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

absl::Status RunTrialJob(const TrialJob& job) {
  GLEAN_ASSIGN_OR_RETURN(glean::v1::SweepPlan plan, ReadSweepPlan(job.dir));
  const bool refit = job.trial == RefitIndex(plan);
  const std::string config_path = TrialConfigPath(job.dir, job.trial);
  if (job.trial < 0 || job.trial > plan.trials_size() || (refit && !Exists(config_path))) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--trial = ", job.trial, "; sweep ", plan.id(), " has trials 0..", plan.trials_size() - 1,
        refit ? " (its refit is laid out by glean sweep --refit)" : ""));
  }
  const std::string result_path = TrialResultPath(job.dir, job.trial);
  if (Exists(result_path)) {
    std::fprintf(stderr, "trial %d of sweep %s is scored already\n", job.trial, plan.id().c_str());
    return absl::OkStatus();
  }
  const std::string train_dir = TrialTrainDir(job.dir, job.trial);
  if (!Exists(train::ModelPath(train_dir))) {
    train::TrainJob train;
    train.config_path = config_path;
    train.out_dir = train_dir;
    train.resume = Exists(train::CheckpointPath(train_dir));
    train.threads = job.threads;
    train.stop_requested = job.stop_requested;
    GLEAN_RETURN_IF_ERROR(train::RunTrainJob(train));
  }
  GLEAN_ASSIGN_OR_RETURN(models::Model model, models::ReadModelFile(train::ModelPath(train_dir)));
  if (refit) {
    GLEAN_RETURN_IF_ERROR(WriteTrainingFigures(model, job.trial, {}, result_path));
    std::fprintf(stderr, "refit (trial %d) of sweep %s: trained, REC/T %.4f\n", job.trial,
                 plan.id().c_str(), model.provenance.final_reconstruction);
    return absl::OkStatus();
  }
  GLEAN_ASSIGN_OR_RETURN(std::vector<models::Trajectory> validation,
                         models::ReadSequencesCsv(ValidationPath(job.dir)));
  const absl::Time start = absl::Now();
  glean::v1::SweepTrialResult result;
  if (plan.sim_address().empty()) {
    GLEAN_ASSIGN_OR_RETURN(
        result, ScoreOnValidation(model, validation, plan.config().scoring(), job.threads));
  } else {
    GLEAN_ASSIGN_OR_RETURN(
        result, ScoreInSimulator(model, validation, ValidationScenesPath(job.dir),
                                 plan.config().scoring(), job.threads, plan.sim_address()));
  }
  result.set_score_wall_s(absl::ToDoubleSeconds(absl::Now() - start));
  GLEAN_RETURN_IF_ERROR(WriteTrainingFigures(model, job.trial, result, result_path));
  std::fprintf(stderr, "trial %d of sweep %s: validation RMSE %.4f, GD %.2e over %d plans\n",
               job.trial, plan.id().c_str(), result.rmse(), result.gd(), result.plans());
  return absl::OkStatus();
}

}  // namespace glean::sweep
