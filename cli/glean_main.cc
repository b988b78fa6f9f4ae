// The glean command-line tool: parses the command line (CLI11; each subcommand declares its own
// flags in its *_flags.cc) and runs the subcommand given.
#include <vector>

#include "CLI/CLI.hpp"
#include "base/version.h"
#include "cli/subcommands.h"
#include "flags/parse_command_line.h"

int main(int argc, char** argv) {
  CLI::App app(
      "glean: GLean planning with PV-RNNs: train, generate, plan, the paper's "
      "experiments, meta-prior sweeps, and health checks of the daemons",
      "glean");
  app.set_version_flag("--version", glean::VersionLine("glean"));
  app.require_subcommand(1);
  CLI::App* experiment = app.add_subcommand("experiment", "The paper's experiments");
  experiment->require_subcommand(1);
  const std::vector<glean::cli::Subcommand> commands = {
      glean::cli::AddTrain(&app),
      glean::cli::AddGenerate(&app),
      glean::cli::AddPlan(&app),
      glean::cli::AddExperimentBranching(experiment),
      glean::cli::AddExperimentArm(experiment),
      glean::cli::AddHealth(&app),
      glean::cli::AddDefaults(&app),
      glean::cli::AddSweep(&app),
      glean::cli::AddSweepTrial(&app),
  };
  return glean::flags::RunSubcommand(app, argc, argv, commands);
}
