#include "experiments/arm_closed_loop_table.h"

#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"

namespace glean::experiments {
namespace {

client::ModelInfo Model() {
  client::ModelInfo m;
  m.name = "arm_intermediate";
  m.version = 1;
  m.kind = "glean";
  return m;
}

ArmRun Example(int test, int run, const char* mode, bool success, double error_cm) {
  ArmRun r;
  r.model = "arm_intermediate";
  r.version = 1;
  r.kind = "glean";
  r.test = test;
  r.run = run;
  r.mode = mode;
  r.success = success;
  r.placement_error_cm = error_cm;
  r.rmse = 0.02;
  r.gd = 1e-4;
  r.executed_rmse = 0.03;
  r.executed_gd = 2e-4;
  if (std::string(mode) == "closed") {
    r.steps = 79;
    r.step_s_median = 0.040 + 0.01 * test;
    r.step_s_p99 = 0.080 + 0.01 * test;
    r.round_trip_s_median = 0.045 + 0.01 * test;
    r.round_trip_s_p99 = 0.090 + 0.01 * test;
    r.deadline_misses = test;
    r.late_frames = 1;
    r.clamped_values = 2;
    r.perturbations_applied = 1;
  }
  return r;
}

TEST(ArmClosedLoopTableTest, OpenAndClosedRowsOverTheClosedJobs) {
  const std::vector<client::ModelInfo> models = {Model()};
  const std::vector<ArmRun> runs = {
      Example(0, 0, "open", true, 1.0),  Example(0, 0, "closed", true, 1.0),
      Example(1, 0, "open", false, 9.0), Example(1, 0, "closed", true, 3.0),
      Example(2, 0, "open", true, 50.0),  // no closed run: not in the table
  };
  const std::vector<LoopSummary> loops = SummariseLoops(models, runs);
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_EQ(loops[0].mode, "open");
  EXPECT_EQ(loops[0].episodes, 2);
  EXPECT_EQ(loops[0].successes, 1);
  EXPECT_EQ(loops[0].error_cm, 1.0);
  EXPECT_EQ(loops[1].mode, "closed");
  EXPECT_EQ(loops[1].episodes, 2);
  EXPECT_EQ(loops[1].successes, 2);
  EXPECT_DOUBLE_EQ(loops[1].error_cm, 2.0);
  EXPECT_DOUBLE_EQ(loops[1].error_cm_sem, 1.0);  // sd sqrt(2) over sqrt(2)
  EXPECT_EQ(loops[1].steps, 158);
  EXPECT_EQ(loops[1].deadline_misses, 1);
  EXPECT_DOUBLE_EQ(loops[1].step_s_p99, 0.09);  // the highest of the runs' p99s

  const std::string md = ClosedLoopTableMd(loops);
  EXPECT_TRUE(absl::StrContains(md, "## Closed loop beside open loop")) << md;
  EXPECT_TRUE(absl::StrContains(md, "[closed_loop.svg](closed_loop.svg)")) << md;
  EXPECT_TRUE(absl::StrContains(
      md,
      "| arm_intermediate | open | 2 | 50.0 % | 1.00 +- 0.00 | 0.0200 | 1.00e-04 | 0.0300 | "
      "2.00e-04 | -- | -- | -- | -- | 0 | 0 / 0 |"))
      << md;
  EXPECT_TRUE(absl::StrContains(md,
                                "| arm_intermediate | closed | 2 | 100.0 % | 2.00 +- 1.00 | 0.0200 "
                                "| 1.00e-04 | 0.0300 | 2.00e-04 | 40.0 / 90.0 | 45.0 / 100.0 | "
                                "1 / 158 | 2 | 4 | 2 / 0 |"))
      << md;

  // Every CSV row has as many cells as the widened header.
  const std::string header =
      "table,model,version,kind,runs,episodes,kld_pq_sum,kld_pq_mean,rmse,rmse_sd,gd,gd_sd,"
      "success_pct,error_cm,error_cm_sd," +
      ClosedLoopCsvColumns();
  const size_t cells = std::vector<std::string>(absl::StrSplit(header, ',')).size();
  for (const LoopSummary& s : loops) {
    const std::string row = ClosedLoopCsvRow(s);
    EXPECT_EQ(std::vector<std::string>(absl::StrSplit(row.substr(0, row.size() - 1), ',')).size(),
              cells)
        << row;
  }
  EXPECT_TRUE(
      absl::StartsWith(ClosedLoopCsvRow(loops[1]), "closed_loop,arm_intermediate,1,glean,"));
  const std::string old_row = "exp2,a,1,glean,1,1,0,0,0,0,0,0,0,0,0";
  EXPECT_EQ(std::vector<std::string>(absl::StrSplit(old_row + ClosedLoopCsvBlanks(), ',')).size(),
            cells);
}

TEST(ArmClosedLoopTableTest, OpenLoopOnlyRunsHaveNoTable) {
  const std::vector<client::ModelInfo> models = {Model()};
  const std::vector<LoopSummary> loops =
      SummariseLoops(models, {Example(0, 0, "open", true, 1.0), Example(1, 0, "open", true, 1.0)});
  EXPECT_TRUE(loops.empty());
  EXPECT_EQ(ClosedLoopTableMd(loops), "");
}

}  // namespace
}  // namespace glean::experiments
