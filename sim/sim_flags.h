// The subcommands of glean-sim, each declaring its own flags (CLI11): generate, replay and render
// (dataset_flags.cc), serve (serve_flags.cc). Each adds itself to `parent` and returns the
// function that runs it once the command line has parsed; the function returns the exit code.
#ifndef GLEAN_SIM_SIM_FLAGS_H_
#define GLEAN_SIM_SIM_FLAGS_H_

#include <string>

#include "CLI/CLI.hpp"
#include "absl/status/status.h"
#include "flags/parse_command_line.h"
#include "sim/episode.h"

namespace glean::sim {

flags::Subcommand AddGenerate(CLI::App* parent);
flags::Subcommand AddReplay(CLI::App* parent);
flags::Subcommand AddRender(CLI::App* parent);
flags::Subcommand AddServe(CLI::App* parent);

// How an episode runs, as every subcommand takes it.
struct EpisodeFlags {
  double frame_duration_s = 0.1;
  std::string contact_rule = "slide";
};

// Adds --frame_duration_s and --contact_rule to `app`, bound to *flags (which must outlive the
// parse); `what` ends their help ("" or, for serve, what a request that names none gets).
void AddEpisodeFlags(CLI::App* app, EpisodeFlags* flags, const std::string& what);

// Sets the frame duration and the contact rule of *options from `flags`; INVALID_ARGUMENT naming
// --contact_rule for an unknown rule.
absl::Status ApplyEpisodeFlags(const EpisodeFlags& flags, EpisodeOptions* options);

// The exit code of a dataset subcommand's outcome: 0 ok; 2 INVALID_ARGUMENT (a flag's value will
// not do), 1 any other error, said on stderr as "glean-sim <command>: <message>".
int ExitCode(const std::string& command, const absl::Status& status);

}  // namespace glean::sim

#endif  // GLEAN_SIM_SIM_FLAGS_H_
