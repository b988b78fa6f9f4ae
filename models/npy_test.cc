// Tests of the .npy reader and writer.
#include "models/npy.h"

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "base/atomic_file.h"
#include "gtest/gtest.h"
#include "tests/testing/status_testing.h"

namespace glean::models {
namespace {

using ::glean::testing::HasError;

// A [2, 3, 4] array of distinct values.
NpyArray Array3d() {
  NpyArray a;
  a.shape = {2, 3, 4};
  for (int i = 0; i < 24; ++i) a.values.push_back(0.25 * i - 1.5);
  return a;
}

// The header length of a version 1.0 file.
size_t HeaderLength(const std::string& bytes) {
  return static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
}

// Replaces the one occurrence of `from` in the header of the version 1.0 file `bytes` with `to`
// and fixes up the header length.
std::string EditHeader(std::string bytes, const std::string& from, const std::string& to) {
  const size_t header_len = HeaderLength(bytes);
  const size_t at = bytes.find(from, 10);
  EXPECT_NE(at, std::string::npos) << "no '" << from << "' in the header";
  if (at == std::string::npos) return bytes;
  EXPECT_LE(at + from.size(), 10 + header_len) << "'" << from << "' is not in the header";
  bytes.replace(at, from.size(), to);
  const size_t new_len = header_len + to.size() - from.size();
  bytes[8] = static_cast<char>(new_len & 0xff);
  bytes[9] = static_cast<char>(new_len >> 8);
  return bytes;
}

// Rewrites a version 1.0 file as `major`.0, whose header length takes four bytes.
std::string AsVersion(std::string bytes, int major) {
  bytes[6] = static_cast<char>(major);
  bytes.insert(10, std::string(2, '\0'));
  return bytes;
}

TEST(NpyTest, SerializeWritesAVersion1HeaderAlignedTo64Bytes) {
  const std::string bytes = SerializeNpy(Array3d());
  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(bytes[6], '\x01');
  EXPECT_EQ(bytes[7], '\x00');
  const size_t header_len = HeaderLength(bytes);
  EXPECT_EQ((10 + header_len) % 64, 0u);
  EXPECT_EQ(bytes[10 + header_len - 1], '\n');
  const std::string header = bytes.substr(10, header_len);
  EXPECT_NE(header.find("'descr': '<f8'"), std::string::npos) << header;
  EXPECT_NE(header.find("'fortran_order': False"), std::string::npos) << header;
  EXPECT_NE(header.find("'shape': (2, 3, 4)"), std::string::npos) << header;
  EXPECT_EQ(bytes.size(), 10 + header_len + 24 * sizeof(double));
}

TEST(NpyTest, SerializeWritesAOneAxisShapeAsAPythonOneTuple) {
  NpyArray a;
  a.shape = {3};
  a.values = {1, 2, 3};
  const std::string bytes = SerializeNpy(a);
  EXPECT_NE(bytes.find("'shape': (3,)"), std::string::npos);
}

TEST(NpyTest, RoundTripsAOneAxisArrayBitForBit) {
  NpyArray a;
  a.shape = {7};
  a.values = {0.0,
              -0.0,
              1.0 / 3,
              -2.5e-300,
              std::numeric_limits<double>::denorm_min(),
              std::numeric_limits<double>::max(),
              123456789.125};
  auto parsed = ParseNpy(SerializeNpy(a));
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->shape, a.shape);
  ASSERT_EQ(parsed->values.size(), a.values.size());
  for (size_t i = 0; i < a.values.size(); ++i) {
    EXPECT_EQ(parsed->values[i], a.values[i]) << "element " << i;
    EXPECT_EQ(std::signbit(parsed->values[i]), std::signbit(a.values[i])) << "element " << i;
  }
}

TEST(NpyTest, RoundTripsAThreeAxisArrayInCOrder) {
  const NpyArray a = Array3d();
  auto parsed = ParseNpy(SerializeNpy(a));
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->shape, (std::vector<int64_t>{2, 3, 4}));
  EXPECT_EQ(parsed->values, a.values);
}

TEST(NpyTest, RoundTripsAnEmptyArray) {
  NpyArray a;
  a.shape = {0, 5};
  auto parsed = ParseNpy(SerializeNpy(a));
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->shape, (std::vector<int64_t>{0, 5}));
  EXPECT_TRUE(parsed->values.empty());
}

TEST(NpyTest, ParsesVersions2And3WithAFourByteHeaderLength) {
  const NpyArray a = Array3d();
  for (int major : {2, 3}) {
    auto parsed = ParseNpy(AsVersion(SerializeNpy(a), major));
    ASSERT_TRUE(parsed.ok()) << "version " << major << ": " << parsed.status();
    EXPECT_EQ(parsed->shape, a.shape) << "version " << major;
    EXPECT_EQ(parsed->values, a.values) << "version " << major;
  }
}

TEST(NpyTest, ToleratesKeysInAnyOrderAndExtraSpaces) {
  std::string bytes = SerializeNpy(Array3d());
  bytes = EditHeader(bytes, "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3, 4), }",
                     "{'shape':(2,3,4),  'fortran_order' :False,'descr':   '<f8'}");
  auto parsed = ParseNpy(bytes);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->shape, (std::vector<int64_t>{2, 3, 4}));
}

TEST(NpyTest, RejectsABadMagic) {
  const std::string good = SerializeNpy(Array3d());
  std::string bytes = good;
  bytes[0] = 'x';
  EXPECT_TRUE(HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument, {"magic"}));
  bytes = good;
  bytes[5] = 'Z';
  EXPECT_TRUE(HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument, {"magic"}));
  EXPECT_TRUE(HasError(ParseNpy("").status(), absl::StatusCode::kInvalidArgument, {"magic"}));
  EXPECT_TRUE(HasError(ParseNpy(good.substr(0, 6)).status(), absl::StatusCode::kInvalidArgument,
                       {"magic"}));
}

TEST(NpyTest, RejectsAnUnsupportedVersionByte) {
  for (int major : {0, 4, 255}) {
    std::string bytes = SerializeNpy(Array3d());
    bytes[6] = static_cast<char>(major);
    EXPECT_TRUE(HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument,
                         {"unsupported format version", std::to_string(major)}))
        << "version " << major;
  }
}

TEST(NpyTest, RejectsATruncatedHeader) {
  const std::string good = SerializeNpy(Array3d());
  const size_t header_len = HeaderLength(good);
  for (size_t size : {size_t{10}, size_t{40}, 10 + header_len - 1}) {
    EXPECT_TRUE(HasError(ParseNpy(good.substr(0, size)).status(),
                         absl::StatusCode::kInvalidArgument, {"truncated header"}))
        << "size " << size;
  }
  // A version 2.0 file too short to hold its four-byte header length.
  EXPECT_TRUE(HasError(ParseNpy(AsVersion(good, 2).substr(0, 11)).status(),
                       absl::StatusCode::kInvalidArgument, {"truncated header"}));
}

TEST(NpyTest, RejectsAHeaderWithoutAKey) {
  const std::string bytes = EditHeader(SerializeNpy(Array3d()), "'descr'", "'dtype'");
  EXPECT_TRUE(
      HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument, {"no 'descr' key"}));
}

TEST(NpyTest, RejectsFloat32) {
  const std::string bytes = EditHeader(SerializeNpy(Array3d()), "'<f8'", "'<f4'");
  EXPECT_TRUE(HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument,
                       {"dtype '<f4'", "not supported"}));
}

TEST(NpyTest, RejectsBigEndianFloat64) {
  const std::string bytes = EditHeader(SerializeNpy(Array3d()), "'<f8'", "'>f8'");
  EXPECT_TRUE(HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument,
                       {"dtype '>f8'", "not supported"}));
}

TEST(NpyTest, RejectsFortranOrder) {
  const std::string bytes = EditHeader(SerializeNpy(Array3d()), "False", "True");
  EXPECT_TRUE(HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument,
                       {"fortran_order is True"}));
}

TEST(NpyTest, RejectsAMalformedShape) {
  const std::string good = SerializeNpy(Array3d());
  for (const char* shape : {"[2, 3, 4]", "(2, x, 4)", "(2, -3, 4)", "(2, 3.5, 4)", "24"}) {
    const std::string bytes = EditHeader(good, "(2, 3, 4)", shape);
    EXPECT_TRUE(HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument,
                         {"malformed shape", shape}))
        << "shape " << shape;
  }
}

TEST(NpyTest, RejectsAnAbsurdShape) {
  const std::string good = SerializeNpy(Array3d());
  for (const char* shape :
       {"(100000000000, 100000000000)", "(100000000000,)", "(65536, 65536, 65536)"}) {
    const std::string bytes = EditHeader(good, "(2, 3, 4)", shape);
    EXPECT_TRUE(
        HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument, {"too large"}))
        << "shape " << shape;
  }
}

TEST(NpyTest, RejectsAPayloadTruncatedByOneByte) {
  std::string bytes = SerializeNpy(Array3d());
  bytes.pop_back();
  EXPECT_TRUE(HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument,
                       {"payload is 191 bytes", "needs 192", "truncated"}));
}

TEST(NpyTest, RejectsAPayloadWithExtraBytes) {
  std::string bytes = SerializeNpy(Array3d());
  bytes.push_back('\0');
  const absl::Status status = ParseNpy(bytes).status();
  EXPECT_TRUE(
      HasError(status, absl::StatusCode::kInvalidArgument, {"payload is 193 bytes", "needs 192"}));
  EXPECT_EQ(status.message().find("truncated"), absl::string_view::npos) << status;
}

TEST(NpyTest, RejectsAShapeThatDisagreesWithThePayload) {
  const std::string bytes = EditHeader(SerializeNpy(Array3d()), "(2, 3, 4)", "(2, 3, 5)");
  EXPECT_TRUE(HasError(ParseNpy(bytes).status(), absl::StatusCode::kInvalidArgument,
                       {"payload is 192 bytes", "needs 240"}));
}

TEST(NpyTest, ParsesTheReferenceTrainingSet) {
  auto bytes = ReadFile(GLEAN_SOURCE_DIR "/data/branching_path/train/path_2g_60_softmax10.npy");
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  auto parsed = ParseNpy(*bytes);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->shape, (std::vector<int64_t>{60, 30, 20}));
  ASSERT_EQ(parsed->values.size(), 60u * 30 * 20);
  // Softmax-encoded: the first group of the first step is a probability vector.
  double sum = 0;
  for (int q = 0; q < 10; ++q) sum += parsed->values[q];
  EXPECT_NEAR(sum, 1, 1e-9);
}

}  // namespace
}  // namespace glean::models
