#include "base/counter_rng.h"

#include <cmath>

#include "gtest/gtest.h"

namespace glean {
namespace {

TEST(CounterRngTest, SameKeySameDraws) {
  const CounterRng a(42, 7), b(42, 7);
  for (uint64_t i = 0; i < 100; ++i) EXPECT_EQ(a.Bits(i), b.Bits(i));
}

TEST(CounterRngTest, SeedsAndStreamsDiffer) {
  const CounterRng a(42, 7), b(43, 7), c(42, 8);
  int same_seed = 0, same_stream = 0;
  for (uint64_t i = 0; i < 100; ++i) {
    same_seed += a.Bits(i) == b.Bits(i);
    same_stream += a.Bits(i) == c.Bits(i);
  }
  EXPECT_EQ(same_seed, 0);
  EXPECT_EQ(same_stream, 0);
}

TEST(CounterRngTest, UniformMomentsAndRange) {
  const CounterRng rng(1, 0);
  const int n = 200000;
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform(i);
    ASSERT_GT(u, 0.0);
    ASSERT_LE(u, 1.0);
    sum += u;
    sum_sq += u * u;
  }
  const double mean = sum / n, var = sum_sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 0.005);
  EXPECT_NEAR(var, 1.0 / 12.0, 0.002);
}

}  // namespace
}  // namespace glean
