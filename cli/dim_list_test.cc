#include "cli/dim_list.h"

#include "gtest/gtest.h"

namespace glean::cli {
namespace {

const std::vector<std::string> kNames = {"joint_0", "gripper", "block1_x", "block1_y"};

TEST(DimListTest, NamesAndIndicesMix) {
  auto dims = ParseDimList("block1_x, 3,gripper", kNames, "hold_dims");
  ASSERT_TRUE(dims.ok()) << dims.status();
  EXPECT_EQ(*dims, (std::vector<int>{2, 3, 1}));
  auto none = ParseDimList("", kNames, "hold_dims");
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

TEST(DimListTest, AnUnknownEntryIsNamed) {
  for (const char* bad : {"block2_x", "4", "-1", "1.5"}) {
    auto dims = ParseDimList(std::string("gripper,") + bad, kNames, "hold_dims");
    ASSERT_EQ(dims.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(dims.status().message().find(std::string("--hold_dims: '") + bad + "'"),
              std::string::npos)
        << dims.status();
    EXPECT_NE(dims.status().message().find("0..3"), std::string::npos) << dims.status();
  }
}

}  // namespace
}  // namespace glean::cli
