// tests/testing/temp_dir.h: fresh canonical directories, removed with their contents when the
// process that made them exits, kept (and named) under GLEAN_KEEP_TEST_DIRS, and never removed by
// a forked child that exits; a directory it cannot make aborts the test, named.
#include "tests/testing/temp_dir.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "base/atomic_file.h"
#include "gtest/gtest.h"

namespace glean {
namespace {

using ::glean::testing::MakeTempDir;
using ::glean::testing::MakeTempDirIn;

bool IsDirectory(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool Exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

// Runs `child` in a forked copy of this process, which then calls exit(0) and so runs the
// destructors of static objects; returns what `child` returned, read through a pipe.
std::string InForkedChildThatExits(const std::function<std::string()>& child) {
  int fds[2];
  if (::pipe(fds) != 0) return "pipe failed";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    const std::string out = child();
    (void)!::write(fds[1], out.data(), out.size());
    ::close(fds[1]);
    std::exit(0);
  }
  ::close(fds[1]);
  std::string out;
  char buf[256];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof(buf))) > 0;) out.append(buf, n);
  ::close(fds[0]);
  int status = -1;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "the child did not exit with 0";
  return out;
}

TEST(TempDirTest, MakesAFreshEmptyCanonicalDirectoryWithThePrefix) {
  const std::string a = MakeTempDir("temp_dir_test_");
  const std::string b = MakeTempDir("temp_dir_test_");
  EXPECT_NE(a, b);
  for (const std::string& dir : {a, b}) {
    ASSERT_TRUE(IsDirectory(dir)) << dir;
    EXPECT_TRUE(std::filesystem::is_empty(dir)) << dir;
    EXPECT_EQ(RealPath(dir).value(), dir);
    const std::filesystem::path path(dir);
    EXPECT_EQ(path.parent_path(), std::filesystem::canonical(::testing::TempDir())) << dir;
    EXPECT_EQ(path.filename().string().rfind("temp_dir_test_", 0), 0u) << dir;
    EXPECT_EQ(path.filename().string().size(), std::string("temp_dir_test_XXXXXX").size()) << dir;
  }
}

TEST(TempDirTest, MakesItUnderTheGivenParentWithOrWithoutATrailingSlash) {
  const std::string parent = MakeTempDir("temp_dir_test_");
  const std::string inner = MakeTempDirIn(parent, "inner_");
  const std::string slashed = MakeTempDirIn(parent + "/", "inner_");
  EXPECT_EQ(std::filesystem::path(inner).parent_path(), parent);
  EXPECT_EQ(std::filesystem::path(slashed).parent_path(), parent);
  EXPECT_TRUE(IsDirectory(inner) && IsDirectory(slashed)) << inner << " " << slashed;
}

TEST(TempDirTest, TheProcessThatMadeItRemovesTheWholeTreeWhenItExits) {
  const std::string dir = InForkedChildThatExits([] {
    ::unsetenv("GLEAN_KEEP_TEST_DIRS");
    const std::string made = MakeTempDir("temp_dir_test_");
    (void)MakeDirectories(made + "/a/b");
    (void)WriteFileAtomically(made + "/a/b/file", "x");
    return made;
  });
  ASSERT_EQ(dir.rfind("/", 0), 0u) << dir;
  EXPECT_FALSE(Exists(dir)) << dir << " is still there after its process exited";
}

TEST(TempDirTest, AForkedChildThatExitsLeavesItsParentsDirectories) {
  const std::string dir = MakeTempDir("temp_dir_test_");
  ASSERT_TRUE(WriteFileAtomically(dir + "/file", "x").ok());
  const std::string child = InForkedChildThatExits([] {
    ::unsetenv("GLEAN_KEEP_TEST_DIRS");
    return std::string("exited");
  });
  ASSERT_EQ(child, "exited");
  EXPECT_TRUE(Exists(dir + "/file")) << "the child removed " << dir;
}

TEST(TempDirTest, KeptAndNamedOnStderrWhenGLEAN_KEEP_TEST_DIRSIsSet) {
  const std::string log = MakeTempDir("temp_dir_test_") + "/stderr.txt";
  const std::string dir = InForkedChildThatExits([&log] {
    ::setenv("GLEAN_KEEP_TEST_DIRS", "1", 1);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    return MakeTempDir("temp_dir_test_");
  });
  ASSERT_EQ(dir.rfind("/", 0), 0u) << dir;
  EXPECT_TRUE(IsDirectory(dir)) << dir << " was removed";
  EXPECT_EQ(ReadFile(log).value_or(""), "GLEAN_KEEP_TEST_DIRS: kept " + dir + "\n");
  std::filesystem::remove_all(dir);  // kept by the child; this process did not register it
}

TEST(TempDirDeathTest, AbortsNamingTheDirectoryItCannotMake) {
  EXPECT_DEATH(MakeTempDirIn("/nonexistent-dir", "temp_dir_test_"),
               "MakeTempDir: mkdtemp '/nonexistent-dir/temp_dir_test_XXXXXX' failed: No such file "
               "or directory");
}

}  // namespace
}  // namespace glean
