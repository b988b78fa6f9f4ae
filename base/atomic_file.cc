#include "base/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace glean {
namespace {

// A temporary is the target's name, this, and mkstemp's six characters.
constexpr char kTemporaryInfix[] = ".tmp.";

absl::Status ErrnoError(absl::string_view what, absl::string_view path, int err) {
  std::string message = absl::StrCat(what, " '", path, "': ", std::strerror(err));
  if (err == ENOENT) return absl::NotFoundError(message);
  if (err == EACCES || err == EPERM) return absl::PermissionDeniedError(message);
  if (err == ENOSPC || err == EDQUOT) return absl::ResourceExhaustedError(message);
  return absl::InternalError(message);
}

std::string DirectoryOf(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string BaseNameOf(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// True for `<base>.tmp.` and six characters of mkstemp's alphabet.
bool IsTemporaryOf(absl::string_view entry, absl::string_view base) {
  const std::string prefix = absl::StrCat(base, kTemporaryInfix);
  if (entry.size() != prefix.size() + 6 || !absl::StartsWith(entry, prefix)) return false;
  for (char c : entry.substr(prefix.size())) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

}  // namespace

absl::StatusOr<int> RemoveStaleTemporaries(absl::string_view path) {
  const std::string target(path);
  const std::string dir = DirectoryOf(target), base = BaseNameOf(target);
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return ErrnoError("cannot list the directory of", target, errno);
  int removed = 0;
  absl::Status status;
  while (const dirent* e = ::readdir(d)) {
    if (!IsTemporaryOf(e->d_name, base)) continue;
    const std::string stale = absl::StrCat(dir, "/", e->d_name);
    if (::unlink(stale.c_str()) == 0) {
      ++removed;
    } else if (errno != ENOENT && status.ok()) {
      status = ErrnoError("cannot remove the stale temporary", stale, errno);
    }
  }
  ::closedir(d);
  if (!status.ok()) return status;
  return removed;
}

absl::StatusOr<std::string> ReadFile(absl::string_view path, int64_t max_bytes) {
  const std::string p(path);
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ErrnoError("cannot open", p, errno);
  auto too_large = [&](int64_t size) {
    ::close(fd);
    return absl::FailedPreconditionError(
        absl::StrCat("'", p, "' is ", size, " bytes or more; at most ", max_bytes));
  };
  struct stat st;
  if (::fstat(fd, &st) == 0 && st.st_size > max_bytes) return too_large(st.st_size);
  std::string out;
  char buffer[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      return ErrnoError("cannot read", p, err);
    }
    if (n == 0) break;
    // A pipe or a growing file has no size to check up front.
    if (static_cast<int64_t>(out.size()) + n > max_bytes) return too_large(out.size() + n);
    out.append(buffer, static_cast<size_t>(n));
  }
  ::close(fd);
  return out;
}

absl::Status WriteFileAtomically(absl::string_view path, absl::string_view contents) {
  const std::string target(path);
  std::string temp = absl::StrCat(target, kTemporaryInfix, "XXXXXX");
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) return ErrnoError("cannot create a temporary file for", target, errno);
  auto fail = [&](absl::string_view what, int err) {
    ::close(fd);
    ::unlink(temp.c_str());
    return ErrnoError(what, target, err);
  };
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("cannot write", errno);
    }
    written += static_cast<size_t>(n);
  }
  if (::fchmod(fd, 0644) != 0) return fail("cannot set the mode of", errno);
  if (::fsync(fd) != 0) return fail("cannot flush", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    return ErrnoError("cannot close", target, err);
  }
  if (::rename(temp.c_str(), target.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    return ErrnoError("cannot rename into", target, err);
  }
  // Make the rename itself durable.
  const std::string dir = DirectoryOf(target);
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> RealPath(absl::string_view path) {
  const std::string p(path);
  char* resolved = ::realpath(p.c_str(), nullptr);
  if (resolved == nullptr) return ErrnoError("cannot resolve", p, errno);
  std::string out(resolved);
  std::free(resolved);
  return out;
}

absl::Status MakeDirectories(absl::string_view path) {
  std::string p(path);
  if (p.empty()) return absl::InvalidArgumentError("empty directory path");
  for (size_t i = 1; i <= p.size(); ++i) {
    if (i == p.size() || p[i] == '/') {
      const std::string prefix = p.substr(0, i);
      if (::mkdir(prefix.c_str(), 0755) != 0 && errno != EEXIST) {
        return ErrnoError("cannot create directory", prefix, errno);
      }
    }
  }
  struct stat st;
  if (::stat(p.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return absl::FailedPreconditionError(absl::StrCat("'", p, "' exists and is not a directory"));
  }
  return absl::OkStatus();
}

}  // namespace glean
