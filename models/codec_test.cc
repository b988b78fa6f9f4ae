// Tests of the Gaussian-softmax codec (docs/numerics.md sec. 1.2-1.3).
#include "models/codec.h"

#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "gtest/gtest.h"
#include "models/eigen_types.h"
#include "tests/testing/status_testing.h"

namespace glean::models {
namespace {

// The codec of the 2D branching-path task: x and y in [0, 1], sigma 0.005, 10 bins each.
Codec Reference2dCodec() { return Codec({{"x", "", 0, 1, 0.005, 10}, {"y", "", 0, 1, 0.005, 10}}); }

using ::glean::testing::HasError;

Trajectory OneStep(double x, double y) {
  Trajectory raw(1, 2);
  raw << x, y;
  return raw;
}

TEST(DimCodecTest, ReferencePointsAreALinspaceOfMinToMax) {
  const DimCodec d{"x", "", -2, 3, 0.1, 11};
  EXPECT_DOUBLE_EQ(d.step(), 0.5);
  EXPECT_DOUBLE_EQ(d.reference(0), -2);
  EXPECT_DOUBLE_EQ(d.reference(4), 0);
  EXPECT_DOUBLE_EQ(d.reference(10), 3);
}

TEST(CodecTest, LaysOutDimsAsContiguousGroupsOfTheirBins) {
  const Codec codec({{"a", "", 0, 1, 0.01, 4}, {"b", "", 0, 1, 0.01, 7}, {"c", "", 0, 1, 0.01, 3}});
  EXPECT_EQ(codec.raw_dims(), 3);
  EXPECT_EQ(codec.channels(), 14);
  EXPECT_EQ(codec.offset(0), 0);
  EXPECT_EQ(codec.offset(1), 4);
  EXPECT_EQ(codec.offset(2), 11);
  EXPECT_FALSE(codec.uniform_bins());
  EXPECT_TRUE(Reference2dCodec().uniform_bins());
  EXPECT_EQ(Reference2dCodec().channels(), 20);
}

TEST(CodecTest, EncodeGivesProbabilityVectorsPerGroup) {
  const Codec codec = Reference2dCodec();
  Trajectory raw(5, 2);
  raw << 0, 1, 0.25, 0.75, 0.5, 0.5, 0.123, 0.987, 1, 0;
  auto encoded = codec.Encode(raw);
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  ASSERT_EQ(encoded->rows(), 5);
  ASSERT_EQ(encoded->cols(), 20);
  for (Eigen::Index k = 0; k < raw.rows(); ++k) {
    for (int j = 0; j < codec.raw_dims(); ++j) {
      double sum = 0;
      for (int q = 0; q < codec.dim(j).bins; ++q) {
        const double p = (*encoded)(k, codec.offset(j) + q);
        EXPECT_GE(p, 0) << "step " << k << " dim " << j << " bin " << q;
        EXPECT_LE(p, 1) << "step " << k << " dim " << j << " bin " << q;
        sum += p;
      }
      EXPECT_NEAR(sum, 1, 1e-12) << "step " << k << " dim " << j;
    }
  }
}

TEST(CodecTest, EncodeMatchesTheGaussianSoftmaxFormula) {
  const Codec codec = Reference2dCodec();
  const double x = 0.3, y = 0.71;
  auto encoded = codec.Encode(OneStep(x, y));
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  const double values[2] = {x, y};
  for (int j = 0; j < 2; ++j) {
    const DimCodec& d = codec.dim(j);
    double sum = 0;
    for (int q = 0; q < d.bins; ++q) {
      sum += std::exp(-std::pow(d.reference(q) - values[j], 2) / d.sigma);
    }
    for (int q = 0; q < d.bins; ++q) {
      const double want = std::exp(-std::pow(d.reference(q) - values[j], 2) / d.sigma) / sum;
      EXPECT_NEAR((*encoded)(0, codec.offset(j) + q), want, 1e-15) << "dim " << j << " bin " << q;
    }
  }
}

TEST(CodecTest, TheBinNearestTheValueIsTheLargest) {
  const Codec codec = Reference2dCodec();
  const DimCodec& d = codec.dim(0);
  // No value lies halfway between two reference points, where two bins tie.
  for (double x : {0.0, 0.04, 0.1, 0.2, 0.33, 0.52, 0.61, 0.77, 0.9, 0.97, 1.0}) {
    auto encoded = codec.Encode(OneStep(x, 1 - x));
    ASSERT_TRUE(encoded.ok()) << encoded.status();
    const double values[2] = {x, 1 - x};
    for (int j = 0; j < 2; ++j) {
      const int nearest = static_cast<int>(std::lround((values[j] - d.min) / d.step()));
      int largest = 0;
      for (int q = 1; q < d.bins; ++q) {
        if ((*encoded)(0, codec.offset(j) + q) > (*encoded)(0, codec.offset(j) + largest)) {
          largest = q;
        }
      }
      EXPECT_EQ(largest, nearest) << "value " << values[j] << " dim " << j;
    }
  }
}

TEST(CodecTest, DecodeExactInvertsEncodeOverTheWholeRange) {
  const Codec codec = Reference2dCodec();
  constexpr int kPoints = 1001;  // includes both ends and every reference point
  Trajectory raw(kPoints, 2);
  for (int i = 0; i < kPoints; ++i) {
    raw(i, 0) = static_cast<double>(i) / (kPoints - 1);
    raw(i, 1) = 1 - raw(i, 0);
  }
  auto encoded = codec.Encode(raw);
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  const Trajectory decoded = codec.DecodeExact(*encoded);
  ASSERT_EQ(decoded.rows(), kPoints);
  ASSERT_EQ(decoded.cols(), 2);
  for (int i = 0; i < kPoints; ++i) {
    EXPECT_NEAR(decoded(i, 0), raw(i, 0), 1e-9) << "point " << i;
    EXPECT_NEAR(decoded(i, 1), raw(i, 1), 1e-9) << "point " << i;
  }
}

TEST(CodecTest, DecodeExactInvertsEncodeOnAnOffsetRange) {
  const Codec codec({{"angle", "rad", -3, 5, 0.5, 17}});
  constexpr int kPoints = 161;
  Trajectory raw(kPoints, 1);
  for (int i = 0; i < kPoints; ++i) raw(i, 0) = -3 + 8.0 * i / (kPoints - 1);
  auto encoded = codec.Encode(raw);
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  const Trajectory decoded = codec.DecodeExact(*encoded);
  for (int i = 0; i < kPoints; ++i) EXPECT_NEAR(decoded(i, 0), raw(i, 0), 1e-9) << "point " << i;
}

TEST(CodecTest, DecodeExpectationIsBiasedTowardTheCentreNearTheEnds) {
  // The reference decodes by expectation, which is not an exact inverse: an encoded 0 decodes
  // to sum_q p_q r_q = 0.0086824 and an encoded 1 to 1 - 0.0086824.
  const Codec codec = Reference2dCodec();
  auto encoded = codec.Encode(OneStep(0, 1));
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  const Trajectory decoded = codec.DecodeExpectation(*encoded);
  ASSERT_EQ(decoded.rows(), 1);
  ASSERT_EQ(decoded.cols(), 2);
  EXPECT_NEAR(decoded(0, 0), 0.0086824, 1e-6);
  EXPECT_NEAR(decoded(0, 1), 1 - 0.0086824, 1e-6);
}

TEST(CodecTest, DecodeExpectationIsUnbiasedAtTheCentre) {
  const Codec codec = Reference2dCodec();
  auto encoded = codec.Encode(OneStep(0.5, 0.5));
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  const Trajectory decoded = codec.DecodeExpectation(*encoded);
  EXPECT_NEAR(decoded(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(decoded(0, 1), 0.5, 1e-12);
}

TEST(CodecTest, EncodeAcceptsTheEndsOfTheRange) {
  const Codec codec({{"v", "", -1, 2, 0.05, 5}});
  Trajectory raw(2, 1);
  raw << -1, 2;
  EXPECT_TRUE(codec.Encode(raw).ok());
}

TEST(CodecTest, EncodeRejectsNaNNamingTheStepTheDimAndTheValue) {
  const Codec codec = Reference2dCodec();
  Trajectory raw(3, 2);
  raw << 0.1, 0.2, 0.3, 0.4, 0.5, std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(HasError(codec.Encode(raw).status(), absl::StatusCode::kInvalidArgument,
                       {"step 2", "dim 1", "'y'", "nan"}));
}

TEST(CodecTest, EncodeRejectsInfinityNamingTheStepTheDimAndTheValue) {
  const Codec codec = Reference2dCodec();
  Trajectory raw(2, 2);
  raw << 0.1, 0.2, std::numeric_limits<double>::infinity(), 0.4;
  EXPECT_TRUE(HasError(codec.Encode(raw).status(), absl::StatusCode::kInvalidArgument,
                       {"step 1", "dim 0", "'x'", "inf"}));
  raw(1, 0) = -std::numeric_limits<double>::infinity();
  EXPECT_TRUE(HasError(codec.Encode(raw).status(), absl::StatusCode::kInvalidArgument,
                       {"step 1", "dim 0", "'x'", "-inf"}));
}

TEST(CodecTest, EncodeRejectsAValueOutsideTheRangeNamingTheStepTheDimAndTheValue) {
  const Codec codec = Reference2dCodec();
  Trajectory raw(4, 2);
  raw << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 1.25;
  EXPECT_TRUE(HasError(codec.Encode(raw).status(), absl::StatusCode::kInvalidArgument,
                       {"step 3", "dim 1", "'y'", "1.25", "[0, 1]"}));
  raw(3, 1) = 0.8;
  raw(0, 0) = -0.001;
  EXPECT_TRUE(HasError(codec.Encode(raw).status(), absl::StatusCode::kInvalidArgument,
                       {"step 0", "dim 0", "'x'", "-0.001"}));
}

TEST(CodecTest, EncodeRejectsATrajectoryOfTheWrongWidth) {
  const Codec codec = Reference2dCodec();
  Trajectory raw(2, 3);
  raw.setConstant(0.5);
  EXPECT_TRUE(
      HasError(codec.Encode(raw).status(), absl::StatusCode::kInvalidArgument, {"3 dims", "2"}));
}

TEST(CodecValidateTest, AcceptsTheReferenceCodec) {
  EXPECT_TRUE(Reference2dCodec().Validate().ok()) << Reference2dCodec().Validate();
}

TEST(CodecValidateTest, RejectsACodecWithNoDims) {
  EXPECT_TRUE(HasError(Codec().Validate(), absl::StatusCode::kInvalidArgument, {"no dim"}));
}

TEST(CodecValidateTest, RejectsFewerThanTwoBinsNamingTheDim) {
  for (int bins : {1, 0, -3}) {
    const Codec codec({{"x", "", 0, 1, 0.005, 10}, {"speed", "m/s", 0, 1, 0.005, bins}});
    EXPECT_TRUE(HasError(codec.Validate(), absl::StatusCode::kInvalidArgument,
                         {"dim 1", "'speed'", "bins"}))
        << "bins = " << bins;
  }
}

TEST(CodecValidateTest, RejectsMinNotBelowMaxNamingTheDim) {
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<double, double>> bad = {{1, 1}, {2, 1}, {kNaN, 1}, {0, kInf}};
  for (const auto& [min, max] : bad) {
    const Codec codec({{"height", "", min, max, 0.005, 10}});
    EXPECT_TRUE(HasError(codec.Validate(), absl::StatusCode::kInvalidArgument,
                         {"dim 0", "'height'", "min < max"}))
        << "min = " << min << ", max = " << max;
  }
}

TEST(CodecValidateTest, RejectsANonPositiveSigmaNamingTheDim) {
  for (double sigma : {0.0, -0.005, std::numeric_limits<double>::quiet_NaN()}) {
    const Codec codec({{"x", "", 0, 1, 0.005, 10}, {"y", "", 0, 1, sigma, 10}});
    EXPECT_TRUE(
        HasError(codec.Validate(), absl::StatusCode::kInvalidArgument, {"dim 1", "'y'", "sigma"}))
        << "sigma = " << sigma;
  }
}

TEST(CodecValidateTest, RejectsAnAbsurdBinCountWithoutOverflowingTheChannelCount) {
  const Codec codec({{"a", "", 0, 1, 0.01, std::numeric_limits<int>::max()},
                     {"b", "", 0, 1, 0.01, 10},
                     {"c", "", 0, 1, 0.01, std::numeric_limits<int>::max()}});
  EXPECT_GE(codec.channels(), 0);
  EXPECT_GE(codec.offset(2), 0);
  EXPECT_TRUE(HasError(codec.Validate(), absl::StatusCode::kInvalidArgument,
                       {"codec dim 0 ('a'): bins = 2147483647"}));
}

TEST(CodecValidateTest, RejectsTooManyDimsNamingTheCount) {
  const Codec codec(std::vector<DimCodec>(1025, {"x", "", 0, 1, 0.01, 2}));
  EXPECT_TRUE(HasError(codec.Validate(), absl::StatusCode::kInvalidArgument, {"1025 dims"}));
}

}  // namespace
}  // namespace glean::models
