#include "base/thread_pool.h"

#include <algorithm>

namespace glean {
namespace {
// About 50-100 microseconds of spinning before a worker sleeps.
constexpr int kSpinIterations = 20000;

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
}  // namespace

ThreadPool::ThreadPool(int num_threads) {
  const int workers = std::max(1, num_threads) - 1;
  workers_.reserve(workers);
  for (int i = 0; i < workers; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    absl::MutexLock lock(&wake_mutex_);
    stop_.store(true, std::memory_order_release);
    generation_.fetch_add(1, std::memory_order_acq_rel);
    wake_.SignalAll();
  }
  for (std::thread& t : workers_) t.join();
}

int ThreadPool::HardwareThreads() { return std::max(1u, std::thread::hardware_concurrency()); }

void ThreadPool::RunItems() {
  while (true) {
    const int i = next_.fetch_add(1, std::memory_order_acq_rel);
    if (i >= n_) return;
    (*fn_)(i);
    remaining_.fetch_sub(1, std::memory_order_acq_rel);
  }
}

void ThreadPool::WorkerLoop() {
  uint64_t seen = 0;
  while (true) {
    uint64_t current = generation_.load(std::memory_order_acquire);
    for (int spin = 0; current == seen && spin < kSpinIterations; ++spin) {
      CpuRelax();
      current = generation_.load(std::memory_order_acquire);
    }
    if (current == seen) {
      absl::MutexLock lock(&wake_mutex_);
      while ((current = generation_.load(std::memory_order_acquire)) == seen) {
        wake_.Wait(&wake_mutex_);
      }
    }
    seen = current;
    if (stop_.load(std::memory_order_acquire)) return;
    RunItems();
    finished_workers_.fetch_add(1, std::memory_order_acq_rel);
  }
}

void ThreadPool::ParallelFor(int n, const std::function<void(int)>& fn) {
  if (n <= 0) return;
  if (workers_.empty() || n == 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  absl::MutexLock call_lock(&call_mutex_);
  fn_ = &fn;
  n_ = n;
  remaining_.store(n, std::memory_order_relaxed);
  next_.store(0, std::memory_order_relaxed);
  finished_workers_.store(0, std::memory_order_relaxed);
  {
    absl::MutexLock lock(&wake_mutex_);
    generation_.fetch_add(1, std::memory_order_acq_rel);
    wake_.SignalAll();
  }
  RunItems();
  const int workers = static_cast<int>(workers_.size());
  while (remaining_.load(std::memory_order_acquire) > 0 ||
         finished_workers_.load(std::memory_order_acquire) < workers) {
    CpuRelax();
  }
  fn_ = nullptr;
}

}  // namespace glean
