#include "base/work_queue.h"

#include <atomic>
#include <vector>

#include "absl/synchronization/notification.h"
#include "gtest/gtest.h"

namespace glean {
namespace {

TEST(WorkQueueTest, RunsJobsInOrderAndReportsPositions) {
  WorkQueue queue(1, 8);
  absl::Notification release;
  std::vector<int> order;
  absl::Mutex mu;
  ASSERT_EQ(*queue.Submit([&] { release.WaitForNotification(); }), 0);
  for (int i = 0; i < 3; ++i) {
    absl::StatusOr<int> position = queue.Submit([&, i] {
      absl::MutexLock lock(&mu);
      order.push_back(i);
    });
    ASSERT_TRUE(position.ok());
    // Whether or not the worker has taken the first job yet, i + 1 jobs start before this one.
    EXPECT_EQ(*position, i + 1);
  }
  release.Notify();
  ASSERT_TRUE(queue.WaitIdle(absl::Seconds(30)));
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(queue.running(), 0);
  EXPECT_EQ(queue.queued(), 0);
}

TEST(WorkQueueTest, FullQueueIsResourceExhaustedAndStopIsUnavailable) {
  WorkQueue queue(1, 1);
  absl::Notification started, release;
  ASSERT_TRUE(queue
                  .Submit([&] {
                    started.Notify();
                    release.WaitForNotification();
                  })
                  .ok());
  started.WaitForNotification();
  ASSERT_TRUE(queue.Submit([] {}).ok());
  absl::StatusOr<int> refused = queue.Submit([] {});
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_FALSE(queue.WaitIdle(absl::Milliseconds(20)));
  queue.StopAccepting();
  release.Notify();
  EXPECT_EQ(queue.Submit([] {}).status().code(), absl::StatusCode::kUnavailable);
  EXPECT_TRUE(queue.WaitIdle(absl::Seconds(30)));
}

TEST(WorkQueueTest, DestructionRunsWhatIsQueued) {
  std::atomic<int> ran{0};
  {
    WorkQueue queue(2, 100);
    for (int i = 0; i < 50; ++i) ASSERT_TRUE(queue.Submit([&] { ++ran; }).ok());
  }
  EXPECT_EQ(ran.load(), 50);
}

}  // namespace
}  // namespace glean
