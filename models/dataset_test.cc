// Tests of loading datasets from .npy and .csv files.
#include "models/dataset.h"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/string_view.h"
#include "gtest/gtest.h"
#include "models/codec.h"
#include "models/csv.h"
#include "models/eigen_types.h"
#include "models/input_limits.h"
#include "models/npy.h"
#include "models/reference_specs.h"
#include "tests/testing/status_testing.h"
#include "tests/testing/temp_dir.h"

namespace glean::models {
namespace {

constexpr char kTrainNpy[] = GLEAN_SOURCE_DIR "/data/branching_path/train/path_2g_60_softmax10.npy";
constexpr char kTrainCsv[] = GLEAN_SOURCE_DIR "/data/branching_path/train/path_2g_60_softmax10.csv";
constexpr int kTrainSequences = 60;
constexpr int kTimesteps = 30;

Codec Codec2d() { return Branching2dSpec(0.01, 0.005, 0.01).codec; }

using ::glean::testing::HasError;
using ::glean::testing::MakeTempDir;

// `steps` raw steps of a 2-D path from (0, 0) toward (1, 1).
Trajectory RawPath(int steps) {
  Trajectory raw(steps, 2);
  for (int k = 0; k < steps; ++k) {
    raw(k, 0) = static_cast<double>(k) / steps;
    raw(k, 1) = 0.5 * k / steps;
  }
  return raw;
}

// The bytes of an .npy file of `sequences` encoded paths, shape [sequences, steps, C].
std::string EncodedNpy(const Codec& codec, int sequences, int steps) {
  NpyArray array;
  array.shape = {sequences, steps, codec.channels()};
  for (int s = 0; s < sequences; ++s) {
    auto encoded = codec.Encode(RawPath(steps));
    EXPECT_TRUE(encoded.ok()) << encoded.status();
    if (!encoded.ok()) return "";
    array.values.insert(array.values.end(), encoded->data(), encoded->data() + encoded->size());
  }
  return SerializeNpy(array);
}

// Overwrites element `index` of the payload of the .npy file `bytes`.
void SetPayloadValue(std::string* bytes, size_t elements, size_t index, double value) {
  ASSERT_LT(index, elements);
  ASSERT_GE(bytes->size(), elements * sizeof(double));
  const size_t payload = bytes->size() - elements * sizeof(double);
  std::memcpy(bytes->data() + payload + index * sizeof(double), &value, sizeof(double));
}

class ReferenceDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto npy = LoadDataset(kTrainNpy, codec_, kTimesteps);
    ASSERT_TRUE(npy.ok()) << npy.status();
    npy_ = *std::move(npy);
    auto csv = LoadDataset(kTrainCsv, codec_, kTimesteps);
    ASSERT_TRUE(csv.ok()) << csv.status();
    csv_ = *std::move(csv);
  }

  const Codec codec_ = Codec2d();
  Dataset npy_;
  Dataset csv_;
};

TEST_F(ReferenceDatasetTest, BothFilesHoldSixtySequencesOfTheModelsShape) {
  for (const Dataset* d : {&npy_, &csv_}) {
    ASSERT_EQ(d->raw.size(), static_cast<size_t>(kTrainSequences));
    ASSERT_EQ(d->encoded.size(), static_cast<size_t>(kTrainSequences));
    for (int s = 0; s < kTrainSequences; ++s) {
      EXPECT_EQ(d->raw[s].rows(), kTimesteps) << "sequence " << s;
      EXPECT_EQ(d->raw[s].cols(), 2) << "sequence " << s;
      EXPECT_EQ(d->encoded[s].rows(), kTimesteps) << "sequence " << s;
      EXPECT_EQ(d->encoded[s].cols(), 20) << "sequence " << s;
    }
  }
}

TEST_F(ReferenceDatasetTest, TheExactlyDecodedNpyMatchesTheRawCsv) {
  ASSERT_EQ(npy_.raw.size(), csv_.raw.size());
  for (size_t s = 0; s < npy_.raw.size(); ++s) {
    ASSERT_EQ(npy_.raw[s].rows(), csv_.raw[s].rows());
    ASSERT_EQ(npy_.raw[s].cols(), csv_.raw[s].cols());
    const double worst = (npy_.raw[s] - csv_.raw[s]).cwiseAbs().maxCoeff();
    EXPECT_LE(worst, 1e-9) << "sequence " << s;
  }
}

TEST_F(ReferenceDatasetTest, TheEncodedCsvMatchesTheNpy) {
  ASSERT_EQ(npy_.encoded.size(), csv_.encoded.size());
  for (size_t s = 0; s < npy_.encoded.size(); ++s) {
    ASSERT_EQ(npy_.encoded[s].rows(), csv_.encoded[s].rows());
    ASSERT_EQ(npy_.encoded[s].cols(), csv_.encoded[s].cols());
    const double worst = (npy_.encoded[s] - csv_.encoded[s]).cwiseAbs().maxCoeff();
    EXPECT_LE(worst, 1e-9) << "sequence " << s;
  }
}

bool IsDigest(const std::string& digest) {
  const std::string prefix = "fnv1a64:";
  if (!absl::StartsWith(digest, prefix) || digest.size() != prefix.size() + 16) return false;
  for (size_t i = prefix.size(); i < digest.size(); ++i) {
    if (!absl::ascii_isxdigit(digest[i]) || absl::ascii_isupper(digest[i])) return false;
  }
  return true;
}

TEST_F(ReferenceDatasetTest, TheDigestIsAnFnv1a64OfTheEncodedValues) {
  EXPECT_TRUE(IsDigest(npy_.digest)) << npy_.digest;
  EXPECT_TRUE(IsDigest(csv_.digest)) << csv_.digest;
  EXPECT_EQ(npy_.digest, DigestOf(npy_.encoded));
  EXPECT_EQ(csv_.digest, DigestOf(csv_.encoded));
  auto again = LoadDataset(kTrainNpy, codec_, kTimesteps);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->digest, npy_.digest) << "the digest is stable across loads";
}

TEST_F(ReferenceDatasetTest, TheFirstHalfEndsUpperLeftAndTheSecondLowerRight) {
  for (const Dataset* d : {&npy_, &csv_}) {
    ASSERT_EQ(d->raw.size(), static_cast<size_t>(kTrainSequences));
    for (int s = 0; s < kTrainSequences; ++s) {
      const double x = d->raw[s](kTimesteps - 1, 0), y = d->raw[s](kTimesteps - 1, 1);
      if (s < kTrainSequences / 2) {
        EXPECT_LT(x, 0.5) << "sequence " << s;
        EXPECT_GT(y, 0.5) << "sequence " << s;
      } else {
        EXPECT_GE(x, 0.5) << "sequence " << s;
        EXPECT_LE(y, 0.5) << "sequence " << s;
      }
    }
  }
}

TEST(DigestOfTest, IsStableAndSensitiveToEveryValue) {
  MatR<double> a(2, 2);
  a << 1, 2, 3, 4;
  const std::string digest = DigestOf({a});
  EXPECT_EQ(DigestOf({a}), digest);
  // FNV-1a of no bytes is the offset basis.
  EXPECT_EQ(DigestOf({}), "fnv1a64:cbf29ce484222325");
  MatR<double> b = a;
  b(1, 1) = std::nextafter(4.0, 5.0);
  EXPECT_NE(DigestOf({b}), digest);
}

TEST(ParseDatasetTest, ReadsAnEncodedNpy) {
  const Codec codec = Codec2d();
  auto d = ParseDataset("small.npy", EncodedNpy(codec, 2, 5), codec, 5);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->raw.size(), 2u);
  ASSERT_EQ(d->encoded.size(), 2u);
  const Trajectory want = RawPath(5);
  for (int s = 0; s < 2; ++s) {
    ASSERT_EQ(d->raw[s].rows(), 5);
    ASSERT_EQ(d->raw[s].cols(), 2);
    EXPECT_LE((d->raw[s] - want).cwiseAbs().maxCoeff(), 1e-9) << "sequence " << s;
  }
  EXPECT_EQ(d->digest, DigestOf(d->encoded));
}

TEST(ParseDatasetTest, ReadsATwoAxisNpyAsOneSequence) {
  const Codec codec = Codec2d();
  auto encoded = codec.Encode(RawPath(4));
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  NpyArray array;
  array.shape = {4, codec.channels()};
  array.values.assign(encoded->data(), encoded->data() + encoded->size());
  auto d = ParseDataset("one.npy", SerializeNpy(array), codec, 4);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->encoded.size(), 1u);
  EXPECT_EQ(d->encoded[0], *encoded);
}

TEST(ParseDatasetTest, ReadsARawCsvOfTheTrajectoryLayout) {
  const Codec codec = Codec2d();
  auto d = ParseDataset("one.csv", TrajectoryToCsv(RawPath(6), {"x", "y"}), codec, 6);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->raw.size(), 1u);
  ASSERT_EQ(d->encoded.size(), 1u);
  EXPECT_LE((d->raw[0] - RawPath(6)).cwiseAbs().maxCoeff(), 1e-9);
  auto encoded = codec.Encode(d->raw[0]);
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  EXPECT_EQ(d->encoded[0], *encoded);
}

TEST(ParseDatasetTest, RejectsAnNpyWithTheWrongNumberOfSteps) {
  const Codec codec = Codec2d();
  EXPECT_TRUE(HasError(ParseDataset("train.npy", EncodedNpy(codec, 3, 6), codec, 5).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"train.npy", "shape [3, 6, 20]", "T = 5"}));
}

TEST(ParseDatasetTest, RejectsACsvWithTheWrongNumberOfSteps) {
  const Codec codec = Codec2d();
  const std::string csv = SequencesToCsv({RawPath(6), RawPath(6)});
  EXPECT_TRUE(HasError(ParseDataset("train.csv", csv, codec, 5).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"train.csv", "sequence 0 is 6 x 2", "T = 5"}));
}

TEST(ParseDatasetTest, RejectsAnNpyWithTheWrongChannelCount) {
  const Codec codec = Codec2d();
  const Codec wider({{"x", "", 0, 1, 0.005, 11}, {"y", "", 0, 1, 0.005, 11}});
  EXPECT_TRUE(HasError(ParseDataset("train.npy", EncodedNpy(codec, 2, 5), wider, 5).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"train.npy", "shape [2, 5, 20]", "C = 22"}));
}

TEST(ParseDatasetTest, RejectsACsvWithTheWrongNumberOfDims) {
  const Codec codec = Codec2d();
  const std::string csv = "t,x,y,z\n0,0.1,0.2,0.3\n1,0.4,0.5,0.6\n";
  EXPECT_TRUE(HasError(ParseDataset("train.csv", csv, codec, 2).status(),
                       absl::StatusCode::kInvalidArgument, {"train.csv", "2 x 3", "D = 2"}));
}

TEST(ParseDatasetTest, RejectsAnNpyWithoutASequenceAxis) {
  const Codec codec = Codec2d();
  NpyArray array;
  array.shape = {20};
  array.values.assign(20, 0.05);
  EXPECT_TRUE(HasError(ParseDataset("flat.npy", SerializeNpy(array), codec, 1).status(),
                       absl::StatusCode::kInvalidArgument, {"flat.npy", "1 axes"}));
}

TEST(ParseDatasetTest, RejectsNaNInTheNpyPayload) {
  const Codec codec = Codec2d();
  std::string bytes = EncodedNpy(codec, 2, 5);
  // Sequence 1, step 3, channel 12.
  SetPayloadValue(&bytes, 2 * 5 * 20, (1 * 5 + 3) * 20 + 12,
                  std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(HasError(
      ParseDataset("train.npy", bytes, codec, 5).status(), absl::StatusCode::kInvalidArgument,
      {"train.npy", "sequence 1", "step 3", "channel 12", "nan", "not a probability"}));
}

TEST(ParseDatasetTest, RejectsANegativeValueInTheNpyPayload) {
  const Codec codec = Codec2d();
  std::string bytes = EncodedNpy(codec, 1, 5);
  SetPayloadValue(&bytes, 5 * 20, 2 * 20 + 4, -0.25);
  EXPECT_TRUE(HasError(ParseDataset("train.npy", bytes, codec, 5).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"sequence 0", "step 2", "channel 4", "-0.25", "not a probability"}));
}

TEST(ParseDatasetTest, RejectsAGroupThatDoesNotSumToOne) {
  const Codec codec = Codec2d();
  std::string bytes = EncodedNpy(codec, 2, 5);
  // Sequence 0, step 4, dim 1 (channels 10-19): its bins now sum to about 0.5.
  NpyArray array;
  {
    auto parsed = ParseNpy(bytes);
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    array = *std::move(parsed);
  }
  for (int q = 0; q < 10; ++q) array.values[4 * 20 + 10 + q] *= 0.5;
  EXPECT_TRUE(HasError(ParseDataset("train.npy", SerializeNpy(array), codec, 5).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"train.npy", "sequence 0", "step 4", "dim 1", "sum to 0.5", "not 1"}));
}

TEST(ParseDatasetTest, RejectsARawCsvValueOutsideTheCodecRange) {
  const Codec codec = Codec2d();
  const std::string csv = "t,x,y\n0,0.5,0.5\n1,0.6,0.7\n2,0.7,1.5\n";
  EXPECT_TRUE(HasError(ParseDataset("train.csv", csv, codec, 3).status(),
                       absl::StatusCode::kInvalidArgument,
                       {"train.csv", "sequence 0", "step 2", "'y'", "1.5", "outside"}));
}

TEST(ParseDatasetTest, NamesTheFileOnAParseError) {
  const Codec codec = Codec2d();
  EXPECT_TRUE(HasError(ParseDataset("train.csv", "t,x,y\n0,abc,0.5\n", codec, 1).status(),
                       absl::StatusCode::kInvalidArgument, {"train.csv", "line 2", "'abc'"}));
  EXPECT_TRUE(HasError(ParseDataset("train.npy", "not an npy", codec, 1).status(),
                       absl::StatusCode::kInvalidArgument, {"train.npy", "magic"}));
}

TEST(ParseDatasetTest, RejectsAnUnknownFileExtension) {
  const Codec codec = Codec2d();
  for (const char* name : {"train.txt", "train.npz", "train", "train.npy.bak"}) {
    EXPECT_TRUE(HasError(ParseDataset(name, EncodedNpy(codec, 1, 5), codec, 5).status(),
                         absl::StatusCode::kInvalidArgument, {name, "unknown dataset type"}))
        << name;
  }
}

TEST(LoadDatasetTest, AMissingFileIsNotFound) {
  EXPECT_EQ(LoadDataset("/nonexistent/train.npy", Codec2d(), kTimesteps).status().code(),
            absl::StatusCode::kNotFound);
}

}  // namespace
TEST(DatasetLimitsTest, RefusesAFileOverTheSizeLimitBeforeReadingIt) {
  const std::string path = MakeTempDir("dataset_test_") + "/huge_dataset.npy";
  const int fd = ::open(path.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, kMaxDatasetBytes + 1), 0);  // sparse: no disk used
  ::close(fd);
  auto data = LoadDataset(path, Branching2dSpec(0, 0, 0).codec, 30);
  ::unlink(path.c_str());
  EXPECT_TRUE(HasError(data.status(), absl::StatusCode::kFailedPrecondition,
                       {path, "268435457 bytes", "at most 268435456"}));
}

}  // namespace glean::models
