#include "experiments/paper_values.h"

#include "gtest/gtest.h"

namespace glean::experiments {
namespace {

TEST(PaperValuesTest, SettingsComeFromTheMetaPriorsNotTheName) {
  EXPECT_EQ(ArmSetting({0.0008, 0.0004, 0.0002}, 1), MetaPriorSetting::kIntermediate);
  EXPECT_EQ(ArmSetting({0.0008, 0.0004, 0.0002}, 20), MetaPriorSetting::kOther);
  EXPECT_EQ(ArmSetting({0.005, 0.0025, 0.00125}, 1), MetaPriorSetting::kOther);
  EXPECT_EQ(ArmSetting({0.0004, 0.0002}, 1), MetaPriorSetting::kOther);
  EXPECT_EQ(BranchingSetting({0.00001, 0.000005}), MetaPriorSetting::kWeak);
  EXPECT_EQ(BranchingSetting({0.2, 0.1}), MetaPriorSetting::kStrong);
  EXPECT_STREQ(SettingName(MetaPriorSetting::kOther), "");
}

TEST(PaperValuesTest, CellsPrintThePapersFigures) {
  EXPECT_EQ(PlanCells(PaperArmPlan(MetaPriorSetting::kIntermediate)),
            "4.64 | 0.0230 +- 0.00058 | 6.9e-05 +- 8.6e-06");
  EXPECT_EQ(PlanCells(PaperBranchingPlan(MetaPriorSetting::kWeak)),
            "159.1 | 0.0615 +- 0.0042 | 5.2e-06 +- 2.1e-06");
  EXPECT_EQ(PlanCells(PaperComparisonPlan("fm")), "-- | 0.1504 | 6.8e-03");
  EXPECT_EQ(PlanCells(PaperArmPlan(MetaPriorSetting::kOther)), "-- | -- | --");
  EXPECT_EQ(SimCells(PaperComparisonSim("fm")), "0.0 % | --");
  EXPECT_EQ(SimCells(PaperArmSim(MetaPriorSetting::kStrong)), "60.5 % | 2.02 +- 0.11");
  EXPECT_EQ(SplitCell(PaperTargetSplit(MetaPriorSetting::kStrong)), "100.0 / 0.0");
  EXPECT_EQ(SplitCell(PaperPriorSplit(MetaPriorSetting::kOther)), "-");
  EXPECT_EQ(LookAheadCell(PaperLookAheadRmse("glean")), "0.0086");
  EXPECT_EQ(LookAheadCell(PaperLookAheadRmse("unknown")), "--");
}

}  // namespace
}  // namespace glean::experiments
