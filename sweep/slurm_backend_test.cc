#include "sweep/slurm_backend.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace glean::sweep {
namespace {

using ::testing::Contains;

TEST(ArraySpecTest, RunsOfIndicesBecomeRanges) {
  EXPECT_EQ(ArraySpec({0, 1, 2, 3, 5, 7, 8}), "0-3,5,7-8");
  EXPECT_EQ(ArraySpec({4}), "4");
  EXPECT_EQ(ArraySpec({9, 2, 3}), "2-3,9");
}

TEST(SbatchCommandTest, PassesTheUsersOptionsThroughAndLogsEachTaskInItsTrial) {
  SlurmOptions o;
  o.partition = "gpu";
  o.time = "00:30:00";
  o.cpus_per_task = 4;
  o.sbatch_args = {"--mem=4G", "--account=lab"};
  const auto argv = SbatchCommand("/s", "x-1", {1, 3}, o, "/s/slurm/trial.sh");
  EXPECT_EQ(argv.front(), "sbatch");
  EXPECT_EQ(argv.back(), "/s/slurm/trial.sh");
  EXPECT_THAT(argv, Contains("--array=1,3"));
  EXPECT_THAT(argv, Contains("--partition=gpu"));
  EXPECT_THAT(argv, Contains("--time=00:30:00"));
  EXPECT_THAT(argv, Contains("--cpus-per-task=4"));
  EXPECT_THAT(argv, Contains("--output=/s/trials/%a/slurm-%A_%a.out"));
  EXPECT_THAT(argv, Contains("--job-name=glean-sweep-x-1"));
  EXPECT_THAT(argv, Contains("--mem=4G"));
  EXPECT_THAT(argv, Contains("--account=lab"));
  const auto plain = SbatchCommand("/s", "x-1", {0}, SlurmOptions(), "/s/slurm/trial.sh");
  for (const std::string& a : plain) {
    EXPECT_NE(a.rfind("--partition", 0), 0u) << a;
    EXPECT_NE(a.rfind("--time", 0), 0u) << a;
  }
}

TEST(CheckSbatchArgsTest, RefusesWhatTheBackendSetsAndWhatIsNotAnOption) {
  EXPECT_TRUE(CheckSbatchArgs({"--mem=4G", "--qos=short"}).ok());
  EXPECT_THAT(std::string(CheckSbatchArgs({"--array=0-3"}).message()),
              ::testing::HasSubstr("the sweep sets --array itself"));
  EXPECT_THAT(std::string(CheckSbatchArgs({"--output=x"}).message()),
              ::testing::HasSubstr("--output"));
  EXPECT_THAT(std::string(CheckSbatchArgs({"mem"}).message()),
              ::testing::HasSubstr("--sbatch-arg = 'mem'; need a long option"));
}

}  // namespace
}  // namespace glean::sweep
