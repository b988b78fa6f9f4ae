// How every glean binary reads its command line (CLI11): --help and --version print and exit 0;
// a command line that does not parse exits 2, saying why in one line that names the flag.
#ifndef GLEAN_FLAGS_PARSE_COMMAND_LINE_H_
#define GLEAN_FLAGS_PARSE_COMMAND_LINE_H_

#include <functional>
#include <optional>
#include <vector>

#include "CLI/CLI.hpp"

namespace glean::flags {

// Parses argv into the flags bound to `app` and its subcommands. nullopt: it parsed, run on.
// Otherwise the code main exits with: 0 after --help or --version (printed on stdout); 2 after
// a command line that does not parse (an unknown flag or one of another subcommand, a bad or
// missing value, no or an unknown subcommand), said on stderr as
// "glean-sim render: unknown flag --port (a flag of glean-sim serve; `glean-sim render --help`
// lists its flags)".
std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv);

// One subcommand of a binary: its CLI11 app (owned by its parent app), which holds the flags bound
// to storage the run function owns, and the function that runs it once the command line parsed,
// returning the exit code.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// ParseCommandLine, then the run of the one of `commands` the line named, for an `app` that
// requires a subcommand. Returns main's exit code.
int RunSubcommand(CLI::App& app, int argc, char** argv, const std::vector<Subcommand>& commands);

}  // namespace glean::flags

#endif  // GLEAN_FLAGS_PARSE_COMMAND_LINE_H_
