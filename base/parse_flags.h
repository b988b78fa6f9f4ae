// The command line of a binary whose flags are absl flags (the load and soak benchmarks), with
// --help and --version as users expect them. glean, glean-server and glean-sim use CLI11
// instead (flags/parse_command_line.h).
#ifndef GLEAN_BASE_PARSE_FLAGS_H_
#define GLEAN_BASE_PARSE_FLAGS_H_

#include <vector>

#include "absl/strings/string_view.h"

namespace glean {

// absl::ParseCommandLine, except that --help (and --helpshort, --help=substring) lists the
// program's own flags (every flag defined outside abseil: the main file's and those of the
// libraries it links) under `usage` and exits 0, not 1 with
// "No flags matched"; --version prints VersionLine(program) and exits 0. Returns the positional
// arguments, argv[0] first. Call once, from main, before any thread starts.
std::vector<char*> ParseFlags(int argc, char** argv, absl::string_view program,
                              absl::string_view usage);

}  // namespace glean

#endif  // GLEAN_BASE_PARSE_FLAGS_H_
