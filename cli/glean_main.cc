// The glean command-line tool: parses the command line (CLI11; each subcommand declares its own
// flags in its *_flags.cc) and runs the subcommand given.
#include <cstdio>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/strings/str_join.h"
#include "base/version.h"
#include "cli/subcommands.h"

namespace {

// "glean experiment arm": the command line's subcommands as far as it named them.
std::string CommandName(const CLI::App& app) {
  std::string name = app.get_name();
  const CLI::App* at = &app;
  for (;;) {
    const std::vector<CLI::App*> chosen = at->get_subcommands();
    if (chosen.empty()) return name;
    at = chosen.front();
    name += " " + at->get_name();
  }
}

// A command line that did not parse: exit code 2 and why on stderr. Flags no subcommand on the
// line declares come first, named, since CLI11 reports a missing required flag before them.
int Refuse(const CLI::App& app, const CLI::ParseError& error) {
  const std::string command = CommandName(app);
  std::vector<std::string> unknown, unexpected;
  for (const std::string& arg : app.remaining(true)) {
    if (arg.size() > 1 && arg[0] == '-') {
      unknown.push_back(arg.substr(0, arg.find('=')));
    } else {
      unexpected.push_back(arg);
    }
  }
  if (!unknown.empty()) {
    std::fprintf(stderr, "%s: unknown flag %s (`%s --help` lists its flags)\n", command.c_str(),
                 absl::StrJoin(unknown, ", ").c_str(), command.c_str());
  } else if (!unexpected.empty()) {
    std::fprintf(stderr, "%s: unknown command or argument '%s' (`%s --help` lists them)\n",
                 command.c_str(), absl::StrJoin(unexpected, " ").c_str(), command.c_str());
  } else {
    std::fprintf(stderr, "%s: %s (`%s --help` lists its flags)\n", command.c_str(), error.what(),
                 command.c_str());
  }
  return 2;
}

}  // namespace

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
      glean::cli::AddSweep(&app),
      glean::cli::AddSweepTrial(&app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0 as CLI11 prints them; a command line that does not parse
    // (unknown flag, another subcommand's flag, missing or bad value) exits 2.
    if (e.get_exit_code() == 0) return app.exit(e);
    return Refuse(app, e);
  }
  for (const glean::cli::Subcommand& c : commands) {
    if (c.app->parsed()) return c.run();
  }
  return 2;  // unreachable: require_subcommand(1) refuses a line without one
}
