#include "base/thread_pool.h"

#include <atomic>
#include <vector>

#include "gtest/gtest.h"

namespace glean {
namespace {

TEST(ThreadPoolTest, RunsEveryIndexOnce) {
  ThreadPool pool(3);
  for (int round = 0; round < 200; ++round) {
    std::vector<std::atomic<int>> hits(17);
    pool.ParallelFor(17, [&](int i) { hits[i].fetch_add(1); });
    for (int i = 0; i < 17; ++i) ASSERT_EQ(hits[i].load(), 1) << "round " << round << " i " << i;
  }
}

TEST(ThreadPoolTest, SingleThreadAndEmptyLoops) {
  ThreadPool pool(1);
  EXPECT_EQ(pool.num_threads(), 1);
  int sum = 0;
  pool.ParallelFor(5, [&](int i) { sum += i; });
  EXPECT_EQ(sum, 10);
  pool.ParallelFor(0, [&](int) { sum = -1; });
  EXPECT_EQ(sum, 10);
}

}  // namespace
}  // namespace glean
