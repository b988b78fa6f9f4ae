// `glean experiment arm` end to end: the real glean-server (with the shipped arm model) and the
// real glean-sim on 127.0.0.1, a short run, its report, and --resume; open loop, and closed loop
// with a moved block.
#include <stdlib.h>

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "experiments/arm_runs.h"
#include "glean/v1/report.pb.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "sim/arm_dataset.h"
#include "tests/testing/daemon_process.h"
#include "tests/testing/glean_process.h"
#include "tests/testing/sanitized.h"
#include "tests/testing/temp_dir.h"

namespace glean {
namespace {

using ::glean::testing::DaemonProcess;
using ::glean::testing::MakeTempDir;
using ::glean::testing::RunGlean;

// results.json as the message it prints; a file that is not that message's JSON fails the test.
v1::ArmResults ReadResults(const std::string& path) {
  v1::ArmResults results;
  const auto status =
      google::protobuf::util::JsonStringToMessage(ReadFile(path).value_or(""), &results);
  EXPECT_TRUE(status.ok()) << path << ": " << status.ToString();
  return results;
}

// <dir>/repo serving the shipped `model` as version 1, and the daemons' work dirs; whether they
// were made.
bool PrepareDaemonDirs(const std::string& dir, const std::string& model) {
  const std::string repo = dir + "/repo/" + model + "/1";
  absl::StatusOr<std::string> file =
      ReadFile(GLEAN_SOURCE_DIR "/model_repository/" + model + "/1/model.pb");
  EXPECT_TRUE(file.ok()) << file.status();
  return file.ok() && MakeDirectories(repo).ok() &&
         WriteFileAtomically(repo + "/model.pb", *file).ok() &&
         MakeDirectories(dir + "/server").ok() && MakeDirectories(dir + "/sim").ok();
}

// Both daemons on loopback under a fresh temporary dir: glean-server serving the shipped `model`
// (arm_intermediate unless named), and glean-sim with `sim_flags`.
struct Daemons {
  explicit Daemons(const std::string& dir, const std::string& model = "arm_intermediate",
                   std::vector<std::string> sim_flags = {})
      : dir(dir),
        prepared(PrepareDaemonDirs(dir, model)),
        server(GLEAN_BIN_DIR "/glean-server",
               {"--model_repository=" + dir + "/repo", "--poll_interval=0"}, dir + "/server"),
        sim(GLEAN_BIN_DIR "/glean-sim", WithServe(std::move(sim_flags)), dir + "/sim") {}
  static std::vector<std::string> WithServe(std::vector<std::string> flags) {
    flags.insert(flags.begin(), "serve");
    return flags;
  }
  bool ok() const { return prepared && server.ok() && sim.ok(); }
  std::string log() const { return server.log() + sim.log(); }

  const std::string dir;
  const bool prepared;
  DaemonProcess server, sim;
};

// One scenario end to end (over 80 lines): both daemons, a short experiment, every file it
// writes, then a resume that must find nothing left to do.
TEST(ArmExperimentTest, ShortRunWritesTheReportAndResumes) {
  const Daemons daemons(MakeTempDir("arm_experiment_test_"));
  ASSERT_TRUE(daemons.ok()) << daemons.log();
  const std::string& dir = daemons.dir;
  const DaemonProcess &server = daemons.server, &sim = daemons.sim;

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

// The job's open and closed runs in runs.tsv, by mode; fails the test on a file that does not
// read.
std::map<std::string, experiments::ArmRun> RunsByMode(const std::string& path) {
  absl::StatusOr<std::vector<experiments::ArmRun>> runs =
      experiments::ParseArmRuns(ReadFile(path).value_or(""));
  EXPECT_TRUE(runs.ok()) << runs.status();
  std::map<std::string, experiments::ArmRun> by_mode;
  for (const experiments::ArmRun& r : runs.value_or(std::vector<experiments::ArmRun>{})) {
    EXPECT_EQ(by_mode.count(r.mode), 0u) << r.mode;
    by_mode[r.mode] = r;
  }
  return by_mode;
}

// --closed_loop with the task block moved at frame 8: one job gives an open and a closed run,
// both perturbed, the closed one stepped over every frame; the tables, results.json and the plot
// say so, --resume finds nothing left, and runs made with other loop settings are not mixed in.
TEST(ArmExperimentTest, ClosedLoopRunsBesideOpenLoopWithAMovedBlock) {
  const Daemons daemons(MakeTempDir("arm_experiment_test_"));
  ASSERT_TRUE(daemons.ok()) << daemons.log();
  const std::string& dir = daemons.dir;
  const DaemonProcess &server = daemons.server, &sim = daemons.sim;

  const std::string out = dir + "/out";
  const std::vector<std::string> args = {"experiment",
                                         "arm",
                                         "--planner",
                                         server.address(),
                                         "--sim",
                                         sim.address(),
                                         "--test",
                                         GLEAN_SOURCE_DIR "/data/arm",
                                         "--max_tests",
                                         "1",
                                         "--runs",
                                         "1",
                                         "--iterations",
                                         "10",
                                         "--step_iterations",
                                         "2",
                                         "--in_flight",
                                         "1",
                                         "--closed_loop",
                                         "--perturb",
                                         "8:3",
                                         "--out",
                                         out};
  const std::string log = dir + "/glean.log";
  ASSERT_EQ(RunGlean(args, log), 0) << ReadFile(log).value_or("");

  std::map<std::string, experiments::ArmRun> runs = RunsByMode(out + "/runs.tsv");
  ASSERT_EQ(runs.size(), 2u);
  ASSERT_EQ(runs.count("open"), 1u);
  ASSERT_EQ(runs.count("closed"), 1u);
  const experiments::ArmRun& open = runs["open"];
  const experiments::ArmRun& closed = runs["closed"];
  EXPECT_EQ(open.Key(), closed.Key());
  EXPECT_EQ(open.steps, 0);
  EXPECT_EQ(closed.steps, 79);  // frames 1..T-1 observed
  for (const experiments::ArmRun* r : {&open, &closed}) {
    EXPECT_GT(r->rmse, 0) << r->mode;
    EXPECT_LT(r->rmse, 1) << r->mode;
    EXPECT_GT(r->executed_rmse, 0) << r->mode;
    EXPECT_LT(r->executed_rmse, 1) << r->mode;
    EXPECT_GE(r->placement_error_cm, 0) << r->mode;
    EXPECT_LT(r->placement_error_cm, 100) << r->mode;
    EXPECT_GT(r->kld_pq_sum, 0) << r->mode;
    // Frame 8 comes before any grasp: the simulator moved the block in both episodes.
    EXPECT_EQ(r->perturbations_applied, 1) << r->mode;
    EXPECT_EQ(r->perturbations_not_applied, 0) << r->mode;
  }
  // Both loops start from the session's first plan, whose cost is the same figure.
  EXPECT_EQ(open.plan_s, closed.plan_s);
  EXPECT_GT(closed.step_s_median, 0);
  EXPECT_GE(closed.step_s_p99, closed.step_s_median);
  EXPECT_GT(closed.round_trip_s_median, 0);
  EXPECT_GE(closed.round_trip_s_p99, closed.round_trip_s_median);
  EXPECT_GE(closed.deadline_misses, 0);
  EXPECT_LE(closed.deadline_misses, closed.steps);
  EXPECT_EQ(closed.late_frames, 0);  // glean-sim without --real_time never calls a frame late

  const std::string tables = ReadFile(out + "/tables.md").value_or("");
  const size_t at = tables.find("## Closed loop beside open loop");
  ASSERT_NE(at, std::string::npos) << tables;
  EXPECT_NE(tables.find("| arm_intermediate | open | 1 | ", at), std::string::npos) << tables;
  EXPECT_NE(tables.find("| arm_intermediate | closed | 1 | ", at), std::string::npos) << tables;
  EXPECT_NE(tables.find(" / 79 | 0 | ", at), std::string::npos) << tables;
  EXPECT_NE(tables.find("| 1 / 0 |", at), std::string::npos) << tables;
  EXPECT_TRUE(absl::StrContains(tables, "Perturbed (`--perturb 8:3`)")) << tables;
  // The paper's tables hold the open run only.
  EXPECT_TRUE(absl::StrContains(tables, "| arm_intermediate | 1 | ")) << tables;
  const v1::ArmResults results = ReadResults(out + "/results.json");
  EXPECT_TRUE(results.closed_loop());
  EXPECT_EQ(results.perturb_frame(), 8);
  EXPECT_EQ(results.perturb_cm(), 3);
  EXPECT_EQ(results.step_iterations(), 2);
  ASSERT_EQ(results.closed_loop_rows_size(), 2);
  EXPECT_EQ(results.closed_loop_rows(1).mode(), "closed");
  EXPECT_EQ(results.closed_loop_rows(1).steps(), 79);
  const std::string plot = ReadFile(out + "/closed_loop.svg").value_or("");
  EXPECT_TRUE(absl::StartsWith(plot, "<svg")) << plot.substr(0, 200);
  EXPECT_TRUE(absl::StrContains(plot, "arm_intermediate test 0: top view"));

  // --resume has nothing left; without --closed_loop it refuses the directory.
  std::vector<std::string> again = args;
  again.push_back("--resume");
  ASSERT_EQ(RunGlean(again, log), 0) << ReadFile(log).value_or("");
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "0 to do, 2 done"))
      << ReadFile(log).value_or("");
  std::vector<std::string> open_only = again;
  open_only.erase(std::find(open_only.begin(), open_only.end(), "--closed_loop"));
  EXPECT_EQ(RunGlean(open_only, log), 1);
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "closed_loop\t1"))
      << ReadFile(log).value_or("");

  // Held frames go to the control session too, and the goal weight, the command smoothing and
  // the decoding reach it, the settings file and results.json.
  std::vector<std::string> held = args;
  *(std::find(held.begin(), held.end(), "--out") + 1) = dir + "/held";
  for (const char* flag :
       {"--hold_frames=5", "--goal_weight=3", "--goal_weight_schedule=per_observed_frame",
        "--command_smoothing=3", "--decode_posterior_mean"}) {
    held.push_back(flag);
  }
  ASSERT_EQ(RunGlean(held, log), 0) << ReadFile(log).value_or("");
  const std::string settings = ReadFile(dir + "/held/plan_settings.txt").value_or("");
  EXPECT_TRUE(absl::StrContains(settings, "hold_frames\t5\n")) << settings;
  EXPECT_TRUE(absl::StrContains(settings,
                                "goal_weight\t3\ngoal_weight_schedule\tper_observed_frame\n"
                                "command_smoothing\t3\ndecode_posterior_mean\t1\n"))
      << settings;
  const v1::ArmResults held_results = ReadResults(dir + "/held/results.json");
  EXPECT_EQ(held_results.hold_frames(), 5);
  EXPECT_EQ(held_results.goal_weight(), 3);
  EXPECT_EQ(held_results.goal_weight_schedule(), "per_observed_frame");
  EXPECT_EQ(held_results.command_smoothing(), 3);
  EXPECT_TRUE(held_results.decode_posterior_mean());
  std::map<std::string, experiments::ArmRun> held_runs = RunsByMode(dir + "/held/runs.tsv");
  EXPECT_EQ(held_runs["closed"].steps, 79);
  // --resume with another goal weight is refused; a schedule of no known name too.
  std::vector<std::string> reweighted = held;
  *std::find(reweighted.begin(), reweighted.end(), "--goal_weight=3") = "--goal_weight=4";
  reweighted.push_back("--resume");
  EXPECT_EQ(RunGlean(reweighted, log), 1);
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "goal_weight\t4"))
      << ReadFile(log).value_or("");
  std::vector<std::string> unknown = args;
  unknown.push_back("--goal_weight_schedule=sometimes");
  EXPECT_EQ(RunGlean(unknown, log), 1);
  EXPECT_TRUE(absl::StrContains(ReadFile(log).value_or(""), "goal_weight_schedule = 'sometimes'"))
      << ReadFile(log).value_or("");
}

// Test 6 of data/arm_refspread, where the first plan of arm_refspread_closed_intermediate_init20
// (served as `arm` version 1) comes down on the task block: under the old contact rule the open
// loop stalls there and never grasps (at the model's 1000 first-plan iterations in all 10 runs of
// docs/experiments/closed_loop/arm/, and at the 300 and 100 used here in seeds 0-2), while the
// closed loop over the same daemons, with the default rule, replans from what it observes and
// puts the block on the disc (1.4-2.3 cm in those runs).
TEST(ArmExperimentTest, TheClosedLoopReachesTheGoalWhereTheOldRuleStalled) {
  const std::string dir = MakeTempDir("arm_experiment_test_");
  absl::StatusOr<std::vector<sim::ArmSequence>> tests =
      sim::ReadArmDataset(GLEAN_SOURCE_DIR "/data/arm_refspread", "test");
  ASSERT_TRUE(tests.ok()) << tests.status();
  ASSERT_GT(tests->size(), 6u);
  ASSERT_TRUE(sim::WriteArmDataset(dir + "/scene6", "test", {(*tests)[6]}).ok());
  // Smaller first plans than the model's 1000 iterations of 120 candidates, so that the
  // sanitizer builds stay quick.
  const bool sanitized = ::glean::testing::kSanitized;
  const std::string iterations = sanitized ? "100" : "300";
  const std::string candidates = sanitized ? "24" : "0";
  const std::string model = "arm_refspread_closed_intermediate_init20";
  const std::vector<std::string> args = {"experiment",   "arm",     "--test",       dir + "/scene6",
                                         "--models",     model,     "--runs",       "1",
                                         "--in_flight",  "1",       "--iterations", iterations,
                                         "--candidates", candidates};
  const std::string log = dir + "/glean.log";

  const Daemons stall(dir + "/stall", model, {"--contact_rule=stall"});
  ASSERT_TRUE(stall.ok()) << stall.log();
  std::vector<std::string> open = args;
  open.insert(open.end(), {"--planner", stall.server.address(), "--sim", stall.sim.address(),
                           "--out", dir + "/open"});
  ASSERT_EQ(RunGlean(open, log), 0) << ReadFile(log).value_or("");
  std::map<std::string, experiments::ArmRun> stalled = RunsByMode(dir + "/open/runs.tsv");
  ASSERT_EQ(stalled.count("open"), 1u);
  EXPECT_FALSE(stalled["open"].success);
  EXPECT_TRUE(absl::StrContains(stalled["open"].failures, "hit_block")) << stalled["open"].failures;
  EXPECT_TRUE(absl::StrContains(stalled["open"].failures, "no_grasp")) << stalled["open"].failures;

  const Daemons slide(dir + "/slide", model);
  ASSERT_TRUE(slide.ok()) << slide.log();
  std::vector<std::string> closed = args;
  closed.insert(closed.end(), {"--planner", slide.server.address(), "--sim", slide.sim.address(),
                               "--out", dir + "/closed", "--closed_loop"});
  ASSERT_EQ(RunGlean(closed, log), 0) << ReadFile(log).value_or("");
  std::map<std::string, experiments::ArmRun> runs = RunsByMode(dir + "/closed/runs.tsv");
  ASSERT_EQ(runs.count("closed"), 1u);
  const experiments::ArmRun& reached = runs["closed"];
  EXPECT_EQ(reached.steps, 79);
  EXPECT_TRUE(reached.success) << reached.failures;
  EXPECT_LT(reached.placement_error_cm, 3.0);
  EXPECT_FALSE(absl::StrContains(reached.failures, "no_grasp")) << reached.failures;
}

}  // namespace
}  // namespace glean
