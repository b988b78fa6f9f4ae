#include "experiments/report_json.h"

#include <cmath>
#include <limits>

#include "glean/v1/report.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"

namespace glean::experiments {
namespace {

TEST(ReportJsonTest, NanAndZerosPrintAsValidJsonThatReadsBack) {
  v1::ArmResults results;
  results.set_tests(2);
  v1::ArmResults::Model* m = results.add_models();
  m->set_name("arm_\"quoted\"\n");
  m->set_rmse(std::numeric_limits<double>::quiet_NaN());
  m->set_trained_seed(18446744073709551615u);
  absl::StatusOr<std::string> json = ReportJson(results);
  ASSERT_TRUE(json.ok()) << json.status();
  EXPECT_NE(json->find("\"rmse\": \"NaN\""), std::string::npos) << *json;
  EXPECT_NE(json->find("\"hold_frames\": 0"), std::string::npos) << *json;
  EXPECT_NE(json->find("\"look_ahead\": []"), std::string::npos) << *json;
  EXPECT_EQ(json->back(), '\n');

  v1::ArmResults back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(*json, &back).ok()) << *json;
  ASSERT_EQ(back.models_size(), 1);
  EXPECT_EQ(back.models(0).name(), "arm_\"quoted\"\n");
  EXPECT_TRUE(std::isnan(back.models(0).rmse()));
  EXPECT_EQ(back.models(0).trained_seed(), 18446744073709551615u);
  EXPECT_EQ(back.tests(), 2);
}

}  // namespace
}  // namespace glean::experiments
