#include "cli/sweep_command.h"

#include <cstdio>
#include <vector>

#include "absl/strings/str_cat.h"
#include "base/atomic_file.h"
#include "base/status_macros.h"
#include "base/subprocess.h"
#include "models/io/text_proto.h"
#include "sweep/install.h"
#include "sweep/local_backend.h"
#include "sweep/selection.h"
#include "sweep/slurm_backend.h"
#include "sweep/sweep_directory.h"
#include "sweep/sweep_report.h"
#include "sweep/trial_runner.h"

namespace glean::cli {
namespace {

absl::StatusOr<std::vector<glean::v1::SweepTrialResult>> ReadResults(
    const std::string& dir, const glean::v1::SweepPlan& plan) {
  std::vector<glean::v1::SweepTrialResult> results;
  for (const auto& t : plan.trials()) {
    const std::string path = sweep::TrialResultPath(dir, t.index());
    GLEAN_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
    glean::v1::SweepTrialResult r;
    GLEAN_RETURN_IF_ERROR(models::ParseTextProto(text, path, &r));
    results.push_back(std::move(r));
  }
  return results;
}

absl::Status RunBackend(const SweepCommand& c, const std::string& dir,
                        const glean::v1::SweepPlan& plan, const std::vector<int>& pending) {
  GLEAN_ASSIGN_OR_RETURN(std::string glean, SelfExecutable());
  if (c.backend == "local") {
    sweep::LocalOptions o;
    o.glean = glean;
    o.jobs = c.jobs;
    o.stop_requested = c.stop_requested;
    return sweep::RunTrialsLocally(dir, pending, o);
  }
  sweep::SlurmOptions o;
  o.glean = glean;
  o.partition = c.partition;
  o.time = c.time;
  o.cpus_per_task = c.cpus_per_task;
  o.sbatch_args = c.sbatch_args;
  o.poll = c.poll;
  o.timeout = c.timeout;
  o.stop_requested = c.stop_requested;
  return sweep::RunTrialsOnSlurm(dir, plan.id(), pending, o);
}

}  // namespace

absl::Status RunSweep(const SweepCommand& c) {
  if (c.backend != "local" && c.backend != "slurm") {
    return absl::InvalidArgumentError(
        absl::StrCat("--backend = '", c.backend, "'; need 'local' or 'slurm'"));
  }
  if (c.cpus_per_task < 1 || c.cpus_per_task > 1024) {
    return absl::InvalidArgumentError(
        absl::StrCat("--cpus-per-task = ", c.cpus_per_task, "; need 1..1024"));
  }
  if (c.jobs < 0 || c.jobs > 1024) {
    return absl::InvalidArgumentError(absl::StrCat("--jobs = ", c.jobs, "; need 0..1024"));
  }
  if (!c.install.empty()) GLEAN_RETURN_IF_ERROR(sweep::CheckInstallTarget(c.install));
  GLEAN_RETURN_IF_ERROR(sweep::CheckSbatchArgs(c.sbatch_args));
  GLEAN_RETURN_IF_ERROR(MakeDirectories(c.out_dir));
  GLEAN_ASSIGN_OR_RETURN(std::string dir, RealPath(c.out_dir));
  GLEAN_ASSIGN_OR_RETURN(glean::v1::SweepPlan plan,
                         sweep::PrepareSweep({c.config_path, dir, c.sim_address, c.resume}));
  std::vector<int> all;
  for (const auto& t : plan.trials()) all.push_back(t.index());
  const std::vector<int> pending = sweep::UnscoredTrials(dir, all);
  std::fprintf(stderr, "sweep %s: %d trials, %zu scored, %zu to run (%s backend)\n",
               plan.id().c_str(), plan.trials_size(), all.size() - pending.size(), pending.size(),
               c.backend.c_str());
  if (!pending.empty()) GLEAN_RETURN_IF_ERROR(RunBackend(c, dir, plan, pending));
  GLEAN_ASSIGN_OR_RETURN(std::vector<glean::v1::SweepTrialResult> results, ReadResults(dir, plan));
  GLEAN_ASSIGN_OR_RETURN(sweep::Selection selection, sweep::SelectWinner(plan, results));
  GLEAN_RETURN_IF_ERROR(sweep::WriteSweepReport(dir, plan, results, selection));
  std::printf("winner: trial %d, %s\n", selection.winner_trial, selection.why.c_str());
  if (c.refit) {
    const int index = sweep::RefitIndex(plan);
    GLEAN_RETURN_IF_ERROR(sweep::PrepareRefit(dir, plan, selection.winner_trial));
    if (!sweep::UnscoredTrials(dir, {index}).empty()) {
      std::fprintf(stderr, "refit of trial %d on all %d sequences (trial %d)\n",
                   selection.winner_trial, plan.sequences(), index);
      GLEAN_RETURN_IF_ERROR(RunBackend(c, dir, plan, {index}));
    }
    GLEAN_ASSIGN_OR_RETURN(std::string text, ReadFile(sweep::TrialResultPath(dir, index)));
    glean::v1::SweepTrialResult refit;
    GLEAN_RETURN_IF_ERROR(models::ParseTextProto(text, sweep::TrialResultPath(dir, index), &refit));
    GLEAN_RETURN_IF_ERROR(sweep::WriteSweepReport(dir, plan, results, selection, &refit));
  }
  std::printf("report: %s/report.md\n", dir.c_str());
  if (!c.install.empty()) {
    GLEAN_ASSIGN_OR_RETURN(std::string path,
                           sweep::InstallWinner(dir, plan, selection, c.install, c.refit));
    std::printf("installed: %s\n", path.c_str());
  }
  return absl::OkStatus();
}

}  // namespace glean::cli
