// `glean sweep` and `glean sweep-trial`: their flags and runs (a trial is sweep/trial_job.h's).
#include <memory>

#include "cli/subcommands.h"
#include "cli/sweep_command.h"
#include "flags/flag_types.h"
#include "sweep/trial_job.h"

namespace glean::cli {

Subcommand AddSweep(CLI::App* parent) {
  auto c = std::make_shared<SweepCommand>();
  CLI::App* app = parent->add_subcommand(
      "sweep",
      "Choose the meta-prior: train a network per trial of a grid (locally or as a Slurm array "
      "job), score each on a held-out validation split, report and pick the winner");
  app->add_option("--config", c->config_path, "the sweep config (protobuf text format)")
      ->required();
  app->add_option("--out", c->out_dir, "the sweep's directory (trials, report)")->required();
  app->add_option("--backend", c->backend, "where trials run: local or slurm")
      ->capture_default_str();
  app->add_flag("--resume", c->resume,
                "continue the sweep in --out: run (or resubmit) only the trials without a result");
  app->add_option("--sim", c->sim_address,
                  "glean-sim (host:port) to score 17-dim models' plans in (success)");
  app->add_flag("--refit", c->refit,
                "then train the winner's setting again on all the sequences (validation ones "
                "too) for the base config's epochs, on the same backend; --install installs that");
  app->add_option("--install", c->install,
                  "put the winner into a model repository as REPO/NAME/<next version>/model.pb");
  const char* local = "Local backend";
  app->add_option("--jobs", c->jobs, "trials at a time (0: the cores)")
      ->capture_default_str()
      ->group(local);
  const char* slurm = "Slurm backend";
  app->add_option("--partition", c->partition, "sbatch --partition (empty: the default)")
      ->group(slurm);
  app->add_option("--time", c->time, "sbatch --time per task (empty: the partition's)")
      ->group(slurm);
  app->add_option("--cpus-per-task", c->cpus_per_task,
                  "sbatch --cpus-per-task, and each trial's threads")
      ->capture_default_str()
      ->group(slurm);
  app->add_option("--sbatch-arg", c->sbatch_args,
                  "another sbatch option, as given (--account=lab, --mem=4G); repeatable")
      ->group(slurm);
  flags::AddDuration(app, "--poll", &c->poll, "how often squeue is asked")->group(slurm);
  flags::AddDuration(app, "--timeout", &c->timeout,
                     "cancel the job when it runs longer than this (0: no limit)")
      ->group(slurm);
  return {app, [c] {
            c->stop_requested = StopOnSignals();
            return Report(RunSweep(*c));
          }};
}

Subcommand AddSweepTrial(CLI::App* parent) {
  auto c = std::make_shared<sweep::TrialJob>();
  CLI::App* app = parent->add_subcommand(
      "sweep-trial",
      "Run one trial of a sweep laid out by `glean sweep` (what its backends start): train, "
      "resuming a checkpoint, then score on the validation split");
  app->add_option("--out", c->dir, "the sweep's directory")->required();
  app->add_option("--trial", c->trial, "the trial's index")->required();
  app->add_option("--threads", c->threads, "training and planning threads (0: all cores)")
      ->capture_default_str();
  return {app, [c] {
            c->stop_requested = StopOnSignals();
            return Report(sweep::RunTrialJob(*c));
          }};
}

}  // namespace glean::cli
