#include "flags/parse_command_line.h"

#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace glean::flags {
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

// The subcommands below `app` that declare `flag` ("--port"), by their full names: where a flag
// given to the wrong subcommand belongs.
void FindOwners(const CLI::App& app, const std::string& name, const std::string& flag,
                std::vector<std::string>* owners) {
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    const std::string sub_name = name + " " + sub->get_name();
    if (sub->get_option_no_throw(flag) != nullptr) owners->push_back(sub_name);
    FindOwners(*sub, sub_name, flag, owners);
  }
}

// A command line that did not parse: why, on stderr, and exit code 2. Flags no subcommand on the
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
  const std::string help = absl::StrCat("`", command, " --help` lists its flags");
  if (!unknown.empty()) {
    std::vector<std::string> owners;
    FindOwners(app, app.get_name(), unknown.front(), &owners);
    const std::string where =
        owners.empty() ? "" : absl::StrCat("a flag of ", absl::StrJoin(owners, ", "), "; ");
    std::fprintf(stderr, "%s: unknown flag %s (%s%s)\n", command.c_str(),
                 absl::StrJoin(unknown, ", ").c_str(), where.c_str(), help.c_str());
  } else if (!unexpected.empty()) {
    std::fprintf(stderr, "%s: unknown command or argument '%s' (`%s --help` lists them)\n",
                 command.c_str(), absl::StrJoin(unexpected, " ").c_str(), command.c_str());
  } else {
    std::fprintf(stderr, "%s: %s (%s)\n", command.c_str(), error.what(), help.c_str());
  }
  return 2;
}

}  // namespace

std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0 as CLI11 prints them; anything else that stops the parse is a
    // command line that does not parse.
    if (e.get_exit_code() == 0) return app.exit(e);
    return Refuse(app, e);
  }
  return std::nullopt;
}

int RunSubcommand(CLI::App& app, int argc, char** argv, const std::vector<Subcommand>& commands) {
  if (std::optional<int> exit_code = ParseCommandLine(app, argc, argv)) return *exit_code;
  for (const Subcommand& c : commands) {
    if (c.app->parsed()) return c.run();
  }
  return 2;  // a command line naming none of `commands`: the app requires one
}

}  // namespace glean::flags
