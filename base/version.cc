#include "base/version.h"

#include "absl/strings/str_cat.h"

namespace glean {

// GLEAN_VERSION and GLEAN_REVISION are defined for this file only (base/CMakeLists.txt), so a
// new revision recompiles one file.
std::string VersionLine(absl::string_view program) {
  return absl::StrCat(program, " ", GLEAN_VERSION, " (git ", GLEAN_REVISION, ")");
}

}  // namespace glean
