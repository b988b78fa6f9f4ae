// The command line of a binary whose flags are absl flags, with --help and --version as users
// expect them.
#ifndef GLEAN_BASE_PARSE_FLAGS_H_
#define GLEAN_BASE_PARSE_FLAGS_H_

#include <vector>

#include "absl/strings/string_view.h"

namespace glean {

// absl::ParseCommandLine, except that --help (and --helpfull, --helpshort, --help=substring)
// lists the flags defined in the file `flags_file` (pass __FILE__ from the file that defines
// them) under `usage` and exits 0, not 1 with "No flags matched"; --version prints
// VersionLine(program) and exits 0. Returns the positional arguments, argv[0] first. Call once,
// from main, before any thread starts.
std::vector<char*> ParseFlags(int argc, char** argv, absl::string_view program,
                              absl::string_view usage, absl::string_view flags_file);

}  // namespace glean

#endif  // GLEAN_BASE_PARSE_FLAGS_H_
