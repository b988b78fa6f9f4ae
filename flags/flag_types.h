// Flag types CLI11 does not have, for every glean binary: absl durations, and integers that may
// not be negative.
#ifndef GLEAN_FLAGS_FLAG_TYPES_H_
#define GLEAN_FLAGS_FLAG_TYPES_H_

#include <string>

#include "CLI/CLI.hpp"
#include "absl/time/time.h"

namespace glean::flags {

// Refuses a negative value for an unsigned flag (CLI11 would wrap "-5" around), naming the flag.
const CLI::Validator& NotNegative();

// --name DURATION in absl's syntax ("10m", "1.5s", "300ms"), into *out, whose value is the
// default shown; a value that does not parse is refused naming the flag.
CLI::Option* AddDuration(CLI::App* app, const std::string& name, absl::Duration* out,
                         const std::string& description);

}  // namespace glean::flags

#endif  // GLEAN_FLAGS_FLAG_TYPES_H_
