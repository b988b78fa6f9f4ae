// A fixed set of worker threads for data-parallel loops over a batch.
#ifndef GLEAN_BASE_THREAD_POOL_H_
#define GLEAN_BASE_THREAD_POOL_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"

namespace glean {

// Runs `fn(i)` for every i in [0, n) across `num_threads` threads, the caller among them.
// Workers spin briefly between loops before they sleep, since a training epoch lasts well under a
// millisecond and a condition-variable wake-up would cost a sizeable part of it.
// Thread-safe: concurrent ParallelFor calls are serialised. Owned by its creator; destruction
// joins the workers.
class ThreadPool {
 public:
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Blocks until every fn(i) has returned. fn must not call ParallelFor on the same pool.
  void ParallelFor(int n, const std::function<void(int)>& fn);

  // The number of hardware threads, at least 1.
  static int HardwareThreads();

 private:
  void WorkerLoop();
  void RunItems();

  std::vector<std::thread> workers_;
  absl::Mutex call_mutex_;  // serialises ParallelFor callers
  absl::Mutex wake_mutex_;
  absl::CondVar wake_;
  std::atomic<uint64_t> generation_{0};
  std::atomic<bool> stop_{false};
  // The loop being run; written by the caller before generation_ is bumped.
  const std::function<void(int)>* fn_ = nullptr;
  int n_ = 0;
  std::atomic<int> next_{0};
  std::atomic<int> remaining_{0};
  // Workers that have finished the current loop. The caller waits for all of them, so that no
  // worker can straddle two loops.
  std::atomic<int> finished_workers_{0};
};

}  // namespace glean

#endif  // GLEAN_BASE_THREAD_POOL_H_
