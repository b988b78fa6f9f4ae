#include "rpc/serving_notice.h"

#include <string>

#include "base/atomic_file.h"
#include "gtest/gtest.h"
#include "tests/testing/temp_dir.h"

namespace glean::rpc {
namespace {

TEST(ServingNoticeTest, ThePortFileHoldsBothPorts) {
  const std::string path = ::glean::testing::MakeTempDir("serving_notice_test_") + "/ports";
  ServingNotice notice{"glean-test", "0.1.0", "127.0.0.1", 50123, "127.0.0.1:0", 9123, path};
  ASSERT_TRUE(AnnounceServing(notice).ok());
  absl::StatusOr<std::string> contents = ReadFile(path);
  ASSERT_TRUE(contents.ok()) << contents.status();
  EXPECT_EQ(*contents, "grpc_port=50123\nmetrics_port=9123\n");
}

TEST(ServingNoticeTest, APortFileItCannotWriteIsNamed) {
  ServingNotice notice{
      "glean-test", "0.1.0", "127.0.0.1", 1, "127.0.0.1:0", 2, "/nonexistent-dir/ports"};
  const absl::Status status = AnnounceServing(notice);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message().substr(0, 11), "port_file: ") << status;
  EXPECT_NE(status.message().find("/nonexistent-dir/ports"), absl::string_view::npos) << status;
}

TEST(ServingNoticeTest, NoPortFileWritesNothing) {
  ServingNotice notice{"glean-test", "0.1.0", "127.0.0.1", 1, "127.0.0.1:0", 2, ""};
  EXPECT_TRUE(AnnounceServing(notice).ok());
}

}  // namespace
}  // namespace glean::rpc
