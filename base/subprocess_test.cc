#include "base/subprocess.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "base/atomic_file.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

using ::glean::testing::MakeTempDir;
using ::testing::HasSubstr;

TEST(RunCommandTest, CapturesBothStreamsAndTheExitCode) {
  auto out = RunCommand({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->exit_code, 3);
  EXPECT_EQ(out->out, "out\n");
  EXPECT_EQ(out->err, "err\n");
}

TEST(RunCommandTest, PassesArgumentsAsTheyAreWithoutAShell) {
  auto out = RunCommand({"/bin/echo", "a b", "$HOME", "'q'"});
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->out, "a b $HOME 'q'\n");
}

TEST(RunCommandTest, AMissingCommandIsNotFound) {
  auto out = RunCommand({"glean-no-such-command"});
  EXPECT_EQ(out.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(out.status().message(), HasSubstr("glean-no-such-command"));
}

TEST(RunCommandTest, ASignalGivesOneTwentyEightPlusItsNumber) {
  auto out = RunCommand({"/bin/sh", "-c", "kill -TERM $$"});
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->exit_code, 128 + SIGTERM);
}

TEST(StartProcessTest, AppendsToTheLogAndReportsTheEnd) {
  const std::string dir = MakeTempDir("subprocess_test.");
  const std::string log = dir + "/log.txt";
  ASSERT_TRUE(WriteFileAtomically(log, "before\n").ok());
  auto pid = StartProcess({"/bin/sh", "-c", "echo one; echo two >&2; exit 4"}, log);
  ASSERT_TRUE(pid.ok()) << pid.status();
  int code = -1;
  bool ended = false;
  for (int i = 0; i < 500 && !ended; ++i) {
    auto polled = ProcessEnded(*pid, &code);
    ASSERT_TRUE(polled.ok()) << polled.status();
    ended = *polled;
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(ended);
  EXPECT_EQ(code, 4);
  EXPECT_EQ(ReadFile(log).value(), "before\none\ntwo\n");
  EXPECT_EQ(TailOfFile(log, 2), "one\ntwo");
  EXPECT_EQ(TailOfFile(dir + "/none", 2), "");
}

}  // namespace
}  // namespace glean
