// `glean sweep --backend slurm` end to end on a real single-node Slurm cluster started on
// 127.0.0.1 for the test (scripts/slurm_cluster.sh: Debian's slurm-wlm and munge): the array job
// gives the local backend's report byte for byte, a failed task is named with its state and its
// log, and --resume resubmits only the failed tasks.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/atomic_file.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "models/io/model_file.h"
#include "tests/testing/glean_process.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/tiny_sweep.h"

namespace glean {
namespace {

using ::testing::HasSubstr;

const std::string kClusterScript = GLEAN_SOURCE_DIR "/scripts/slurm_cluster.sh";

// Under /tmp whatever TMPDIR says: short, for the munge socket lives under it.
std::string TempDir() { return testing::MakeTempDirIn("/tmp", "sweep_slurm_"); }

class SweepSlurmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TempDir();
    cluster_ = dir_ + "/cluster";
    auto started = testing::RunToEnd({"/bin/bash", kClusterScript, "start", cluster_},
                                     dir_ + "/cluster_start.log");
    ASSERT_EQ(started.exit_code, 0) << started.output;
    ::setenv("SLURM_CONF", (cluster_ + "/slurm.conf").c_str(), 1);
  }
  void TearDown() override {
    auto stopped = testing::RunToEnd({"/bin/bash", kClusterScript, "stop", cluster_},
                                     dir_ + "/cluster_stop.log");
    EXPECT_EQ(stopped.exit_code, 0) << stopped.output;
    ::unsetenv("SLURM_CONF");
  }

  testing::Finished Sweep(std::vector<std::string> args) {
    args.insert(args.begin(), "sweep");
    return testing::RunBinary("glean", args, absl::StrCat(dir_, "/run", runs_++, ".log"));
  }

  // Slurm's flags for a test: poll often, never wait past the test's own timeout.
  static std::vector<std::string> OnSlurm(std::vector<std::string> args) {
    for (const char* a :
         {"--backend", "slurm", "--partition", "glean", "--time", "00:10:00", "--cpus-per-task",
          "1", "--sbatch-arg", "--mem=200M", "--poll", "200ms", "--timeout", "4m"}) {
      args.push_back(a);
    }
    return args;
  }

  std::string dir_, cluster_;
  int runs_ = 0;
};

TEST_F(SweepSlurmTest, AnArrayJobGivesTheLocalReportAndResubmitsOnlyFailedTasks) {
  const std::string config = testing::WriteTinySweep(dir_);
  auto local = Sweep({"--config", config, "--out", dir_ + "/local"});
  ASSERT_EQ(local.exit_code, 0) << local.output;
  const std::string local_csv = ReadFile(dir_ + "/local/report.csv").value();

  const std::string out = dir_ + "/slurm";
  auto slurm = Sweep(OnSlurm({"--config", config, "--out", out}));
  ASSERT_EQ(slurm.exit_code, 0) << slurm.output;
  EXPECT_THAT(slurm.output, HasSubstr("array 0-3 (4 tasks)"));
  EXPECT_EQ(ReadFile(out + "/report.csv").value(), local_csv);
  const std::string jobs = ReadFile(out + "/slurm/jobs.tsv").value();
  std::vector<std::string> lines = absl::StrSplit(jobs, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 2u) << jobs;
  const std::string job = lines[1].substr(0, lines[1].find('\t'));
  EXPECT_THAT(lines[1], HasSubstr("--partition=glean"));
  EXPECT_THAT(lines[1], HasSubstr("--mem=200M"));
  for (int t = 0; t < 4; ++t) {
    const std::string log = absl::StrCat(out, "/trials/", t, "/slurm-", job, "_", t, ".out");
    EXPECT_THAT(ReadFile(log).value_or(""), HasSubstr("validation RMSE")) << log;
  }

  // Trial 1 fails (a broken config, nothing trained); trial 3 lost its result and model.
  const std::string trial1 = out + "/trials/1", trial3 = out + "/trials/3";
  const std::string good = ReadFile(trial1 + "/config.textproto").value();
  ASSERT_EQ(std::system(("rm -rf " + trial1 + "/train " + trial1 + "/result.textproto " + trial3 +
                         "/result.textproto " + trial3 + "/train/model.pb")
                            .c_str()),
            0);
  ASSERT_TRUE(WriteFileAtomically(trial1 + "/config.textproto", "name: 'x' bogus: 1\n").ok());
  auto failed = Sweep(OnSlurm({"--config", config, "--out", out, "--resume"}));
  EXPECT_EQ(failed.exit_code, 1) << failed.output;
  EXPECT_THAT(failed.output, HasSubstr("array 1,3 (2 tasks)"));
  EXPECT_THAT(failed.output, HasSubstr("1 of 2 tasks failed (--resume resubmits only those)"));
  EXPECT_THAT(failed.output, HasSubstr("_1): FAILED, exit 1:0"));
  EXPECT_THAT(failed.output, HasSubstr("bogus"));  // the task log's last lines
  EXPECT_TRUE(::access((trial3 + "/result.textproto").c_str(), F_OK) == 0);

  ASSERT_TRUE(WriteFileAtomically(trial1 + "/config.textproto", good).ok());
  auto fixed = Sweep(OnSlurm({"--config", config, "--out", out, "--resume"}));
  ASSERT_EQ(fixed.exit_code, 0) << fixed.output;
  EXPECT_THAT(fixed.output, HasSubstr("array 1 (1 task)"));
  EXPECT_EQ(ReadFile(out + "/report.csv").value(), local_csv);

  // The refit is one more task, and the network it trains is the local backend's.
  auto refit_slurm = Sweep(OnSlurm(
      {"--config", config, "--out", out, "--resume", "--refit", "--install", dir_ + "/repo/s"}));
  ASSERT_EQ(refit_slurm.exit_code, 0) << refit_slurm.output;
  EXPECT_THAT(refit_slurm.output, HasSubstr("array 4 (1 task)"));
  auto refit_local = Sweep({"--config", config, "--out", dir_ + "/local", "--resume", "--refit",
                            "--install", dir_ + "/repo/l"});
  ASSERT_EQ(refit_local.exit_code, 0) << refit_local.output;
  auto on_slurm = models::ReadModelFile(dir_ + "/repo/s/1/model.pb");
  auto on_local = models::ReadModelFile(dir_ + "/repo/l/1/model.pb");
  ASSERT_TRUE(on_slurm.ok() && on_local.ok()) << on_slurm.status() << on_local.status();
  EXPECT_TRUE(on_slurm->provenance.sweep.refit);
  EXPECT_EQ(on_slurm->sequences, 60);
  EXPECT_EQ(on_slurm->weights, on_local->weights);
}

TEST_F(SweepSlurmTest, ASecondSubmissionWaitsForTheFirstAndAStopCancelsTheJob) {
  const std::string config = testing::WriteTinySweep(dir_, /*epochs=*/1000000);
  const std::string out = dir_ + "/long";
  const pid_t first = testing::SpawnGlean(OnSlurm({"sweep", "--config", config, "--out", out}),
                                          dir_ + "/first.log");
  bool submitted = false;
  for (int i = 0; i < 600 && !submitted; ++i) {  // at most 60 s
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::string jobs = ReadFile(out + "/slurm/jobs.tsv").value_or("");
    submitted = std::count(jobs.begin(), jobs.end(), '\n') >= 2;  // the header and the job
  }
  ASSERT_TRUE(submitted) << ReadFile(dir_ + "/first.log").value_or("");
  auto second = Sweep(OnSlurm({"--config", config, "--out", out, "--resume"}));
  EXPECT_EQ(second.exit_code, 1) << second.output;
  EXPECT_THAT(second.output, HasSubstr("of this sweep is still queued or running"));

  ASSERT_EQ(::kill(first, SIGTERM), 0);
  EXPECT_EQ(testing::WaitExit(first), 130) << ReadFile(dir_ + "/first.log").value_or("");
  EXPECT_THAT(ReadFile(dir_ + "/first.log").value_or(""), HasSubstr("cancelled Slurm job"));
}

TEST_F(SweepSlurmTest, ASubmissionSlurmRefusesIsReportedWithSlurmsWords) {
  const std::string config = testing::WriteTinySweep(dir_);
  auto refused = Sweep({"--config", config, "--out", dir_ + "/nopart", "--backend", "slurm",
                        "--partition", "nosuchpartition", "--timeout", "1m"});
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_THAT(refused.output, HasSubstr("sbatch failed (exit 1)"));
  EXPECT_THAT(refused.output, HasSubstr("partition"));
}

}  // namespace
}  // namespace glean
