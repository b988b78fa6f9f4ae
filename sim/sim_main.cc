// glean-sim: the arm task's simulator as a command-line tool. Each subcommand declares its own
// flags (CLI11, as every glean binary) in dataset_flags.cc or serve_flags.cc.
#include <vector>

#include "CLI/CLI.hpp"
#include "base/version.h"
#include "flags/parse_command_line.h"
#include "sim/sim_flags.h"

int main(int argc, char** argv) {
  CLI::App app(
      "glean-sim: the arm task's ODE simulation: datasets, replays, drawings, and the "
      "Simulator service",
      "glean-sim");
  app.set_version_flag("--version", glean::VersionLine("glean-sim"));
  // A flag given twice takes its last value, so that arguments override an image's entrypoint.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.require_subcommand(1);
  const std::vector<glean::flags::Subcommand> commands = {
      glean::sim::AddGenerate(&app),
      glean::sim::AddReplay(&app),
      glean::sim::AddRender(&app),
      glean::sim::AddServe(&app),
  };
  return glean::flags::RunSubcommand(app, argc, argv, commands);
}
