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

// Removes the temporary files that WriteFileAtomically(`path`, ...) left when its process was
// killed mid-write: the entries of path's directory named `<file name of path>.tmp.` and six
// mkstemp characters, nothing else. Only for a directory that one process writes at a time (a
// live writer's temporary would go too). Returns how many were removed.
absl::StatusOr<int> RemoveStaleTemporaries(absl::string_view path);

// Creates `path` and its missing parents.
absl::Status MakeDirectories(absl::string_view path);

// The absolute path of an existing `path`, without "." or ".." or symbolic links; NOT_FOUND
// naming it when it does not resolve.
absl::StatusOr<std::string> RealPath(absl::string_view path);

}  // namespace glean

#endif  // GLEAN_BASE_ATOMIC_FILE_H_
