// Whole-file reads and atomic writes. A write goes to a temporary file beside the target, is
// fsync'ed, then renamed over it, so readers see the old or the new file and never a torn one.
#ifndef GLEAN_BASE_ATOMIC_FILE_H_
#define GLEAN_BASE_ATOMIC_FILE_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace glean {

// The most ReadFile reads unless told less: 2^31 - 1 bytes, the most a protobuf message may be.
inline constexpr int64_t kMaxReadFileBytes = 2147483647;

// Reads the whole file. NOT_FOUND if it does not exist; a file larger than `max_bytes` is
// FAILED_PRECONDITION before anything is read. The message names the path (and the sizes).
absl::StatusOr<std::string> ReadFile(absl::string_view path, int64_t max_bytes = kMaxReadFileBytes);

// Writes `contents` to `path` atomically (temp file, fsync, rename, fsync of the directory).
// On any failure (a full disk among them) the previous file is left untouched and the temporary
// file is removed.
absl::Status WriteFileAtomically(absl::string_view path, absl::string_view contents);

// Creates `path` and its missing parents.
absl::Status MakeDirectories(absl::string_view path);

}  // namespace glean

#endif  // GLEAN_BASE_ATOMIC_FILE_H_
