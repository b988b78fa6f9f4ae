// Fresh temporary directories for tests, removed with everything in them when the test process
// exits. CTest runs every test case as a process of its own, so each case's directories go when
// it ends. Set GLEAN_KEEP_TEST_DIRS (to anything but the empty string) to keep them for a look
// after a failure: their paths are printed to stderr at exit instead.
//
// Only the process that made a directory removes it: daemons and binaries a test starts are
// other executables, and a child forked without exec that calls exit() (a death test, say)
// leaves its parent's directories alone. A process that crashes or is killed keeps its own.
#ifndef GLEAN_TESTS_TESTING_TEMP_DIR_H_
#define GLEAN_TESTS_TESTING_TEMP_DIR_H_

#include <limits.h>
#include <stdlib.h>  // mkdtemp, realpath
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/strings/string_view.h"
#include "gtest/gtest.h"

namespace glean::testing {
namespace temp_dir_internal {

// The directories this process made, each with the pid that made it; destroyed at exit, when it
// removes the ones the exiting process made. One per process, reached through Registry().
// Thread-safe.
class TempDirRegistry {
 public:
  TempDirRegistry() = default;
  TempDirRegistry(const TempDirRegistry&) = delete;
  TempDirRegistry& operator=(const TempDirRegistry&) = delete;

  void Add(std::string path) {
    std::lock_guard<std::mutex> lock(mu_);
    dirs_.push_back({::getpid(), std::move(path)});
  }

  ~TempDirRegistry() {
    const char* keep = std::getenv("GLEAN_KEEP_TEST_DIRS");
    const bool kept = keep != nullptr && keep[0] != '\0';
    const pid_t self = ::getpid();
    std::lock_guard<std::mutex> lock(mu_);
    for (const Dir& dir : dirs_) {
      if (dir.creator != self) continue;
      if (kept) {
        std::fprintf(stderr, "GLEAN_KEEP_TEST_DIRS: kept %s\n", dir.path.c_str());
        continue;
      }
      // Errors are ignored: a test's leftover daemon may still be writing into the tree.
      std::error_code error;
      std::filesystem::remove_all(dir.path, error);
    }
  }

 private:
  struct Dir {
    pid_t creator;
    std::string path;
  };
  std::mutex mu_;
  std::vector<Dir> dirs_;
};

inline TempDirRegistry& Registry() {
  static TempDirRegistry registry;
  return registry;
}

[[noreturn]] inline void Fail(const char* what, const std::string& path) {
  std::fprintf(stderr, "MakeTempDir: %s '%s' failed: %s\n", what, path.c_str(),
               std::strerror(errno));
  std::abort();
}

}  // namespace temp_dir_internal

// Makes a fresh directory `parent`/`prefix`XXXXXX (mkdtemp) and returns its canonical path,
// registered for removal at exit. Aborts, naming the path, when it cannot.
inline std::string MakeTempDirIn(absl::string_view parent, absl::string_view prefix) {
  std::string templ(parent);
  if (templ.empty() || templ.back() != '/') templ += '/';
  templ.append(prefix.data(), prefix.size());
  templ += "XXXXXX";
  std::string made = templ;  // mkdtemp fills in the X's, even when it fails
  if (::mkdtemp(made.data()) == nullptr) temp_dir_internal::Fail("mkdtemp", templ);
  char real[PATH_MAX];
  if (::realpath(made.c_str(), real) == nullptr) temp_dir_internal::Fail("realpath", made);
  temp_dir_internal::Registry().Add(real);
  return real;
}

// The same under ::testing::TempDir() ($TEST_TMPDIR, else $TMPDIR, else /tmp).
inline std::string MakeTempDir(absl::string_view prefix) {
  return MakeTempDirIn(::testing::TempDir(), prefix);
}

}  // namespace glean::testing

#endif  // GLEAN_TESTS_TESTING_TEMP_DIR_H_
