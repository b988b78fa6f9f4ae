// What every `glean` subcommand's flag wiring shares: the subcommand record, the exit codes, the
// stop signals, and flag types CLI11 does not have (absl durations, comma lists).
#ifndef GLEAN_CLI_COMMAND_LINE_H_
#define GLEAN_CLI_COMMAND_LINE_H_

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/status/status.h"
#include "absl/time/time.h"

namespace glean::cli {

// One subcommand of `glean`: its CLI11 app (owned by its parent app), which holds the flags bound
// to storage the run function owns, and the function that runs it once the command line parsed.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// The exit code for a command's outcome: 0 ok, 130 cancelled (a signal), 1 any other error, whose
// message goes to stderr.
int Report(const absl::Status& status);

// SIGINT and SIGTERM ask the running command to stop at its next check (a checkpoint, a cancelled
// plan, the runs so far kept); the flag they set.
const std::atomic<bool>* StopOnSignals();

// "a,b,,c" -> {"a", "b", "c"}.
std::vector<std::string> CommaList(const std::string& text);

// Refuses a negative value for an unsigned flag (CLI11 would wrap "-5" around), naming the flag.
const CLI::Validator& NotNegative();

// --name DURATION in absl's syntax ("10m", "1.5s", "300ms"), into *out; a value that does not
// parse is refused naming the flag.
CLI::Option* AddDuration(CLI::App* app, const std::string& name, absl::Duration* out,
                         const std::string& description);

}  // namespace glean::cli

#endif  // GLEAN_CLI_COMMAND_LINE_H_
