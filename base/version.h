// The line every glean binary prints for --version: the project version and the git revision the
// build was configured from.
#ifndef GLEAN_BASE_VERSION_H_
#define GLEAN_BASE_VERSION_H_

#include <string>

#include "absl/strings/string_view.h"

namespace glean {

// "<program> 0.1.0 (git 1a2b3c4)"; the revision is "unknown" for a build outside git.
std::string VersionLine(absl::string_view program);

}  // namespace glean

#endif  // GLEAN_BASE_VERSION_H_
