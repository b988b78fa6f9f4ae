// The subcommands of `glean`, each declaring its own flags (one file each: train_flags.cc,
// generate_flags.cc, plan_flags.cc, experiment_flags.cc, health_flags.cc, defaults_flags.cc,
// sweep_flags.cc). Each adds itself to `parent` and returns the function that runs it once the
// command line has parsed.
#ifndef GLEAN_CLI_SUBCOMMANDS_H_
#define GLEAN_CLI_SUBCOMMANDS_H_

#include "CLI/CLI.hpp"
#include "cli/command_line.h"

namespace glean::cli {

Subcommand AddTrain(CLI::App* parent);
Subcommand AddGenerate(CLI::App* parent);
Subcommand AddPlan(CLI::App* parent);
Subcommand AddExperimentBranching(CLI::App* experiment);
Subcommand AddExperimentArm(CLI::App* experiment);
Subcommand AddHealth(CLI::App* parent);
Subcommand AddDefaults(CLI::App* parent);
Subcommand AddSweep(CLI::App* parent);
Subcommand AddSweepTrial(CLI::App* parent);

}  // namespace glean::cli

#endif  // GLEAN_CLI_SUBCOMMANDS_H_
