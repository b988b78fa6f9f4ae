// What every `glean` subcommand's flag wiring shares: the subcommand record, the exit codes, the
// stop signals and comma lists (the flag types every binary shares: flags/flag_types.h).
#ifndef GLEAN_CLI_COMMAND_LINE_H_
#define GLEAN_CLI_COMMAND_LINE_H_

#include <atomic>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "flags/parse_command_line.h"

namespace glean::cli {

// One subcommand of `glean`, as every glean binary records its subcommands.
using Subcommand = flags::Subcommand;

// The exit code for a command's outcome: 0 ok, 130 cancelled (a signal), 1 any other error, whose
// message goes to stderr.
int Report(const absl::Status& status);

// SIGINT and SIGTERM ask the running command to stop at its next check (a checkpoint, a cancelled
// plan, the runs so far kept); the flag they set.
const std::atomic<bool>* StopOnSignals();

// "a,b,,c" -> {"a", "b", "c"}.
std::vector<std::string> CommaList(const std::string& text);

}  // namespace glean::cli

#endif  // GLEAN_CLI_COMMAND_LINE_H_
