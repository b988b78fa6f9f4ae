#include "experiments/arm_runs.h"

#include "absl/strings/match.h"
#include "gtest/gtest.h"

namespace glean::experiments {
namespace {

ArmRun Example() {
  ArmRun r;
  r.model = "arm_intermediate";
  r.version = 3;
  r.kind = "glean";
  r.test = 7;
  r.run = 2;
  r.rmse = 0.0231234567890123;
  r.gd = 6.9e-05;
  r.kld_pq_sum = 4.64;
  r.kld_pq_mean = 0.058;
  r.plan_s = 2.25;
  r.success = true;
  r.placement_error_cm = 1.52;
  r.clamped_values = 3;
  r.failures = "dropped,disturbed";
  return r;
}

TEST(ArmRunsTest, LineRoundTripIsExact) {
  const ArmRun r = Example();
  absl::StatusOr<ArmRun> back = ArmRunFromLine(ArmRunToLine(r));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(ArmRunToLine(*back), ArmRunToLine(r));
  EXPECT_EQ(back->rmse, r.rmse);
  EXPECT_EQ(back->failures, r.failures);
  EXPECT_EQ(back->Key(), "arm_intermediate/3/7/2");
  ArmRun none = r;
  none.failures = "";
  EXPECT_EQ(ArmRunFromLine(ArmRunToLine(none))->failures, "");
}

TEST(ArmRunsTest, TornLastLineIsDroppedAndBadFieldsAreNamed) {
  const std::string line = ArmRunToLine(Example());
  const std::string text = ArmRunsHeader() + "\n" + line + "\n" + line.substr(0, 20);
  absl::StatusOr<std::vector<ArmRun>> runs = ParseArmRuns(text);
  ASSERT_TRUE(runs.ok()) << runs.status();
  EXPECT_EQ(runs->size(), 1u);

  std::string bad = line;
  bad.replace(bad.find("\t7\t"), 3, "\tx\t");
  absl::StatusOr<std::vector<ArmRun>> refused = ParseArmRuns(ArmRunsHeader() + "\n" + bad + "\n");
  EXPECT_FALSE(refused.ok());
  EXPECT_TRUE(absl::StrContains(refused.status().message(), "line 2: runs.tsv: field test = 'x'"))
      << refused.status();
  EXPECT_FALSE(ParseArmRuns("not a header\n").ok());
}

ArmRun ClosedExample() {
  ArmRun r = Example();
  r.mode = "closed";
  r.executed_rmse = 0.0187654321;
  r.executed_gd = 1.25e-05;
  r.steps = 79;
  r.step_s_median = 0.0412;
  r.step_s_p99 = 0.0873;
  r.round_trip_s_median = 0.0431;
  r.round_trip_s_p99 = 0.0911;
  r.deadline_misses = 1;
  r.late_frames = 2;
  r.perturbations_applied = 1;
  r.perturbations_not_applied = 0;
  r.grasp_frame = 21;
  r.grasp_offset_x_cm = -1.25;
  r.grasp_offset_y_cm = 0.0625;
  return r;
}

TEST(ArmRunsTest, ClosedLoopFieldsRoundTrip) {
  const ArmRun r = ClosedExample();
  absl::StatusOr<ArmRun> back = ArmRunFromLine(ArmRunToLine(r));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(ArmRunToLine(*back), ArmRunToLine(r));
  EXPECT_EQ(back->mode, "closed");
  EXPECT_EQ(back->executed_rmse, r.executed_rmse);
  EXPECT_EQ(back->executed_gd, r.executed_gd);
  EXPECT_EQ(back->steps, 79);
  EXPECT_EQ(back->step_s_median, 0.0412);
  EXPECT_EQ(back->step_s_p99, 0.0873);
  EXPECT_EQ(back->round_trip_s_median, 0.0431);
  EXPECT_EQ(back->round_trip_s_p99, 0.0911);
  EXPECT_EQ(back->deadline_misses, 1);
  EXPECT_EQ(back->late_frames, 2);
  EXPECT_EQ(back->perturbations_applied, 1);
  EXPECT_EQ(back->perturbations_not_applied, 0);
  EXPECT_EQ(back->grasp_frame, 21);
  EXPECT_EQ(back->grasp_offset_x_cm, -1.25);
  EXPECT_EQ(back->grasp_offset_y_cm, 0.0625);
  // A line written before the grasp columns reads with no grasp.
  std::string before = ArmRunToLine(r);
  for (int k = 0; k < 3; ++k) before.erase(before.rfind('\t'));
  absl::StatusOr<ArmRun> no_grasp = ArmRunFromLine(before);
  ASSERT_TRUE(no_grasp.ok()) << no_grasp.status();
  EXPECT_EQ(no_grasp->grasp_frame, -1);
  EXPECT_EQ(no_grasp->perturbations_applied, 1);
  // The mode is not part of the job's key: one job has an open and a closed run.
  EXPECT_EQ(back->Key(), Example().Key());

  std::string bad = ArmRunToLine(r);
  bad.replace(bad.find("\tclosed\t"), 8, "\tshut\t");
  EXPECT_TRUE(absl::StrContains(ArmRunFromLine(bad).status().message(), "field mode = 'shut'"))
      << ArmRunFromLine(bad).status();
}

// A runs.tsv written before the closed loop existed reads as open runs, whose other new figures
// are zero; a line of the other width under either header is refused.
TEST(ArmRunsTest, OpenLoopOnlyFilesStillRead) {
  const std::string old_header =
      "model\tversion\tkind\ttest\trun\trmse\tgd\tkld_pq_sum\tkld_pq_mean\tplan_s\tsuccess\t"
      "placement_error_cm\tclamped_values\tfailures";
  const std::string old_line =
      "arm_intermediate\t3\tglean\t7\t2\t0.0231\t6.9e-05\t4.64\t0.058\t2.250000\t1\t1.52\t3\t"
      "dropped";
  absl::StatusOr<std::vector<ArmRun>> runs = ParseArmRuns(old_header + "\n" + old_line + "\n");
  ASSERT_TRUE(runs.ok()) << runs.status();
  ASSERT_EQ(runs->size(), 1u);
  EXPECT_EQ((*runs)[0].mode, "open");
  EXPECT_EQ((*runs)[0].placement_error_cm, 1.52);
  EXPECT_EQ((*runs)[0].failures, "dropped");
  EXPECT_EQ((*runs)[0].steps, 0);
  EXPECT_TRUE(absl::StartsWith(ArmRunsHeader(), old_header + "\tmode\t"));

  absl::StatusOr<std::vector<ArmRun>> mixed =
      ParseArmRuns(old_header + "\n" + ArmRunToLine(ClosedExample()) + "\n");
  EXPECT_FALSE(mixed.ok());
  EXPECT_TRUE(absl::StrContains(mixed.status().message(),
                                "line 2: runs.tsv: 29 fields under a "
                                "header of 14"))
      << mixed.status();
  EXPECT_FALSE(ParseArmRuns(ArmRunsHeader() + "\n" + old_line + "\n").ok());
}

}  // namespace
}  // namespace glean::experiments
