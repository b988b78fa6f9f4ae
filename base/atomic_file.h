// Whole-file reads and atomic writes. A write goes to a temporary file beside the target, is
// fsync'ed, then renamed over it, so readers see the old or the new file and never a torn one.
#ifndef GLEAN_BASE_ATOMIC_FILE_H_
#define GLEAN_BASE_ATOMIC_FILE_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace glean {

// Reads the whole file. NOT_FOUND if it does not exist; the message names the path.
absl::StatusOr<std::string> ReadFile(absl::string_view path);

// Writes `contents` to `path` atomically (temp file, fsync, rename, fsync of the directory).
// On any failure (a full disk among them) the previous file is left untouched and the temporary
// file is removed.
absl::Status WriteFileAtomically(absl::string_view path, absl::string_view contents);

// Creates `path` and its missing parents.
absl::Status MakeDirectories(absl::string_view path);

}  // namespace glean

#endif  // GLEAN_BASE_ATOMIC_FILE_H_
