#include "base/atomic_file.h"

#include <dirent.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "gtest/gtest.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

using ::glean::testing::MakeTempDir;

int CountEntries(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  int n = 0;
  while (dirent* e = ::readdir(d))
    n += std::string(e->d_name) != "." && std::string(e->d_name) != "..";
  ::closedir(d);
  return n;
}

TEST(AtomicFileTest, WritesAndReplaces) {
  const std::string dir = MakeTempDir("atomic_file_"), path = dir + "/f.bin";
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  ASSERT_TRUE(WriteFileAtomically(path, std::string("sec\0ond", 7)).ok());
  auto read = ReadFile(path);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(*read, std::string("sec\0ond", 7));
  EXPECT_EQ(CountEntries(dir), 1) << "no temporary file may be left behind";
}

TEST(AtomicFileTest, ReadRefusesAFileOverItsLimitNamingTheSizes) {
  const std::string dir = MakeTempDir("atomic_file_"), path = dir + "/f.bin";
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  auto read = ReadFile(path, 4);
  EXPECT_EQ(read.status().code(), absl::StatusCode::kFailedPrecondition) << read.status();
  EXPECT_NE(read.status().message().find("is 5 bytes or more; at most 4"), std::string::npos)
      << read.status();
  EXPECT_TRUE(ReadFile(path, 5).ok());
}

TEST(AtomicFileTest, RemovesOnlyItsOwnStaleTemporaries) {
  const std::string dir = MakeTempDir("atomic_file_"), path = dir + "/checkpoint.pb";
  for (const char* name : {"checkpoint.pb.tmp.a1B2c3", "checkpoint.pb.tmp.ZZZZZZ", "checkpoint.pb",
                           "checkpoint.pb.tmp.short", "checkpoint.pb.tmp.a1B2c3d",
                           "model.pb.tmp.a1B2c3", "checkpoint.pb.tmp.a-b_c."}) {
    ASSERT_TRUE(WriteFileAtomically(dir + "/" + name, "x").ok());
  }
  auto removed = RemoveStaleTemporaries(path);
  ASSERT_TRUE(removed.ok()) << removed.status();
  EXPECT_EQ(*removed, 2);
  EXPECT_EQ(CountEntries(dir), 5);
  EXPECT_FALSE(ReadFile(dir + "/checkpoint.pb.tmp.a1B2c3").ok());
  EXPECT_TRUE(ReadFile(dir + "/checkpoint.pb").ok());
  EXPECT_TRUE(ReadFile(dir + "/model.pb.tmp.a1B2c3").ok());
  EXPECT_TRUE(ReadFile(dir + "/checkpoint.pb.tmp.a1B2c3d").ok());
}

TEST(AtomicFileTest, MissingFileIsNotFoundAndNamesThePath) {
  auto read = ReadFile("/nonexistent/dir/x.pb");
  EXPECT_EQ(read.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(read.status().message().find("/nonexistent/dir/x.pb"), std::string::npos);
}

TEST(AtomicFileTest, UnwritableDirectoryFailsAndKeepsNothing) {
  const absl::Status s = WriteFileAtomically("/nonexistent/dir/x.pb", "data");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent/dir/x.pb"), std::string::npos);
}

TEST(AtomicFileTest, FailedRenameLeavesNoTemporaryFile) {
  const std::string dir = MakeTempDir("atomic_file_");
  ASSERT_TRUE(MakeDirectories(dir + "/target").ok());
  EXPECT_FALSE(WriteFileAtomically(dir + "/target", "data").ok()) << "cannot replace a directory";
  EXPECT_EQ(CountEntries(dir), 1);
}

TEST(AtomicFileTest, MakeDirectoriesCreatesParents) {
  const std::string dir = MakeTempDir("atomic_file_");
  ASSERT_TRUE(MakeDirectories(dir + "/a/b/c").ok());
  EXPECT_TRUE(MakeDirectories(dir + "/a/b/c").ok()) << "existing directories are fine";
  ASSERT_TRUE(WriteFileAtomically(dir + "/file", "x").ok());
  EXPECT_FALSE(MakeDirectories(dir + "/file/sub").ok()) << "a file is not a directory";
}

}  // namespace
}  // namespace glean
