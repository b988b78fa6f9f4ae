// `glean experiment arm` end to end: the real glean-server (with the shipped arm model) and the
// real glean-sim on 127.0.0.1, a short run, its report, and --resume.
#include <stdlib.h>

#include <algorithm>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "glean/v1/report.pb.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/glean_process.h"

namespace glean {
namespace {

using ::glean::testing::DaemonProcess;
using ::glean::testing::RunGlean;

// results.json as the message it prints; a file that is not that message's JSON fails the test.
v1::ArmResults ReadResults(const std::string& path) {
  v1::ArmResults results;
  const auto status =
      google::protobuf::util::JsonStringToMessage(ReadFile(path).value_or(""), &results);
  EXPECT_TRUE(status.ok()) << path << ": " << status.ToString();
  return results;
}

std::string TempDir() {
  std::string templ = std::string(::testing::TempDir()) + "/arm_experiment_test_XXXXXX";
  return ::mkdtemp(templ.data());
}

// One scenario end to end (over 80 lines): both daemons, a short experiment, every file it
// writes, then a resume that must find nothing left to do.
TEST(ArmExperimentTest, ShortRunWritesTheReportAndResumes) {
  const std::string dir = TempDir();
  const std::string repo = dir + "/repo/arm_intermediate/1";
  ASSERT_TRUE(MakeDirectories(repo).ok());
  absl::StatusOr<std::string> model =
      ReadFile(GLEAN_SOURCE_DIR "/model_repository/arm_intermediate/1/model.pb");
  ASSERT_TRUE(model.ok()) << model.status();
  ASSERT_TRUE(WriteFileAtomically(repo + "/model.pb", *model).ok());
  ASSERT_TRUE(MakeDirectories(dir + "/server").ok());
  ASSERT_TRUE(MakeDirectories(dir + "/sim").ok());
  DaemonProcess server(GLEAN_BIN_DIR "/glean-server",
                       {"--model_repository=" + dir + "/repo", "--poll_interval=0"},
                       dir + "/server");
  ASSERT_TRUE(server.ok()) << server.log();
  DaemonProcess sim(GLEAN_BIN_DIR "/glean-sim", {"serve"}, dir + "/sim");
  ASSERT_TRUE(sim.ok()) << sim.log();

  const std::string out = dir + "/out";
  const std::vector<std::string> args = {"experiment",   "arm",
                                         "--planner",    server.address(),
                                         "--sim",        sim.address(),
                                         "--test",       GLEAN_SOURCE_DIR "/data/arm",
                                         "--max_tests",  "2",
                                         "--runs",       "2",
                                         "--iterations", "10",
                                         "--in_flight",  "2",
                                         "--out",        out};
  const std::string log = dir + "/glean.log";
  ASSERT_EQ(RunGlean(args, log), 0) << ReadFile(log).value_or("");

  const std::string runs = ReadFile(out + "/runs.tsv").value_or("");
  std::vector<std::string> lines = absl::StrSplit(runs, '\n', absl::SkipEmpty());
  EXPECT_EQ(lines.size(), 1u + 2 * 2);  // header, 2 tests x 2 runs
  const std::string tables = ReadFile(out + "/tables.md").value_or("");
  EXPECT_TRUE(absl::StrContains(tables, "## exp2: GLean plans by meta-prior"));
  EXPECT_TRUE(absl::StrContains(tables, "| arm_intermediate | 2 |"));
  EXPECT_TRUE(absl::StrContains(tables, "## exp2sim"));
  // The kept plans (run 0 of both tests) are measured against the true block.
  const size_t miss = tables.find("## Where the plans miss (run 0 of each test)");
  ASSERT_NE(miss, std::string::npos) << tables;
  EXPECT_NE(tables.find("| arm_intermediate | 2 | ", miss), std::string::npos) << tables;
  EXPECT_TRUE(absl::StrContains(ReadFile(out + "/results.json").value_or(""),
                                "\"name\": \"arm_intermediate\""));
  EXPECT_TRUE(absl::StartsWith(ReadFile(out + "/plan_generation.svg").value_or(""), "<svg"));
  EXPECT_TRUE(absl::StartsWith(ReadFile(out + "/executed_top_view.svg").value_or(""), "<svg"));

  // --resume with one more run per test does only the new ones.
  std::vector<std::string> more = args;
  *(std::find(more.begin(), more.end(), "--runs") + 1) = "3";
  more.push_back("--resume");
  ASSERT_EQ(RunGlean(more, log), 0) << ReadFile(log).value_or("");
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "2 to do, 4 done"))
      << ReadFile(log).value_or("");
  lines = absl::StrSplit(ReadFile(out + "/runs.tsv").value_or(""), '\n', absl::SkipEmpty());
  EXPECT_EQ(lines.size(), 1u + 2 * 3);

  // With the model repository, exp2compare: one look-ahead per test, kept for --resume.
  std::vector<std::string> compare = more;
  compare.push_back("--model_repository=" + dir + "/repo");
  compare.push_back("--look_ahead_iterations=5");
  ASSERT_EQ(RunGlean(compare, log), 0) << ReadFile(log).value_or("");
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "1 models x 2 tests; 2 to do"));
  lines = absl::StrSplit(ReadFile(out + "/look_ahead.tsv").value_or(""), '\n', absl::SkipEmpty());
  EXPECT_EQ(lines.size(), 1u + 2);
  const std::string with_compare = ReadFile(out + "/tables.md").value_or("");
  const size_t at = with_compare.find("## exp2compare");
  ASSERT_NE(at, std::string::npos) << with_compare;
  EXPECT_NE(with_compare.find("| arm_intermediate | 2 | 0.0", at), std::string::npos)
      << with_compare.substr(at);
  EXPECT_GT(ReadResults(out + "/results.json").look_ahead_size(), 0);
  ASSERT_EQ(RunGlean(compare, log), 0) << ReadFile(log).value_or("");
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "1 models x 2 tests; 0 to do"));

  // A repository whose file is not the model served is refused, naming the file.
  const std::string other = dir + "/other/arm_intermediate/1";
  ASSERT_TRUE(MakeDirectories(other).ok());
  absl::StatusOr<std::string> si = ReadFile(GLEAN_SOURCE_DIR "/model_repository/arm_si/1/model.pb");
  ASSERT_TRUE(si.ok()) << si.status();
  ASSERT_TRUE(WriteFileAtomically(other + "/model.pb", *si).ok());
  std::vector<std::string> wrong = more;
  wrong.push_back("--model_repository=" + dir + "/other");
  EXPECT_EQ(RunGlean(wrong, log), 1);
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""),
                                "is not the model served as arm_intermediate v1"))
      << ReadFile(log).value_or("");

  // Held frames: --resume refuses to mix them into runs planned without; a fresh --out takes them.
  std::vector<std::string> held = more;
  held.push_back("--hold_frames=5");
  EXPECT_EQ(RunGlean(held, log), 1);
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "hold_frames\t0\nand this run asks"))
      << ReadFile(log).value_or("");
  *(std::find(held.begin(), held.end(), "--out") + 1) = dir + "/held";
  ASSERT_EQ(RunGlean(held, log), 0) << ReadFile(log).value_or("");
  const v1::ArmResults held_results = ReadResults(dir + "/held/results.json");
  EXPECT_EQ(held_results.hold_frames(), 5);
  EXPECT_THAT(held_results.hold_dims(), ::testing::ElementsAre(11, 12, 13, 14, 15, 16));
  EXPECT_TRUE(absl::StrContains(ReadFile(dir + "/held/tables.md").value_or(""),
                                "over frames 1..5 (`--hold_frames 5`)"));

  // An unknown model is a clear error.
  std::vector<std::string> bad = args;
  bad.push_back("--models=nope");
  EXPECT_EQ(RunGlean(bad, log), 1);
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "'nope' is not served"));
}

}  // namespace
}  // namespace glean
