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

}  // namespace
}  // namespace glean::experiments
